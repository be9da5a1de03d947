// Snapshot files: what the writer puts in the species, size_class, velo and pbc fields, files of
// earlier builds (species A/B, pbc "T T T" in 2D) still read, and a cell that is not periodic along
// the axes a run needs is refused. Hand-written files, arithmetic visible.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "jamscale/sim/particles.hpp"
#include "jamscale/sim/snapshot_io.hpp"

namespace sim = jamscale::sim;
namespace fs = std::filesystem;

namespace {

// Writes `text` to a temporary file and reads it as a D-dimensional state.
template <int D>
sim::SnapshotState<D> read_text(const std::string& text, const std::string& name) {
  const fs::path file = fs::temp_directory_path() / ("jamscale_snapshot_io_" + name + ".xyz");
  std::ofstream(file) << text;
  struct Remove {
    fs::path f;
    ~Remove() { fs::remove(f); }
  } remove{file};
  return sim::read_xyz<D>(file);
}

// The particle lines of a snapshot text (everything after the comment line).
std::vector<std::string> particle_lines(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> lines;
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

std::string comment_line(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  return line;
}

template <int D>
sim::Snapshot<D> snapshot_of(const std::vector<double>& d) {
  sim::Snapshot<D> s;
  s.box = sim::box_for_packing_fraction<D>(d, 0.3);
  s.diameter = d;
  s.position = sim::random_particles<D>(d, s.box, 1.0, 2).position;
  return s;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(snapshot_io)

BOOST_AUTO_TEST_CASE(a_2d_snapshot_of_an_earlier_build_still_reads) {
  // As earlier builds wrote it: species A/B (not element symbols), no size_class, pbc "T T T".
  const auto s = read_text<2>(
      "2\n"
      "Lattice=\"4 0 0 1.5 4 0 0 0 2.7999999999999998\" "
      "Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3 Strain=0.375 Time=0.5 pbc=\"T T T\"\n"
      "A 1 1 0 0.5 0.25 0 0\n"
      "B 3 2.5 0 0.69999999999999996 -0.25 0.5 0\n",
      "old_2d");
  BOOST_TEST(s.box.length(0) == 4.0);
  BOOST_TEST(s.box.length(1) == 4.0);
  BOOST_TEST(s.box.offset() == 1.5);
  BOOST_TEST(s.strain == 0.375);
  BOOST_TEST(s.diameter == (std::vector<double>{1.0, 1.4}));
  BOOST_TEST(s.position[1][0] == 3.0);
  BOOST_TEST(s.position[1][1] == 2.5);
  BOOST_TEST(s.velocity[1][1] == 0.5);
}

BOOST_AUTO_TEST_CASE(a_3d_snapshot_of_an_earlier_build_still_reads) {
  const auto s = read_text<3>(
      "2\n"
      "Lattice=\"4 0 0 -1 4 0 0 0 5\" "
      "Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3 Strain=0.25 Time=1 pbc=\"T T T\"\n"
      "A 1 1 1 0.5 0 0 0.125\n"
      "B 3 2.5 4.5 0.69999999999999996 0 0 0\n",
      "old_3d");
  BOOST_TEST(s.box.length(2) == 5.0);
  BOOST_TEST(s.box.offset() == -1.0);
  BOOST_TEST(s.position[1][2] == 4.5);
  BOOST_TEST(s.velocity[0][2] == 0.125);
}

BOOST_AUTO_TEST_CASE(a_3d_snapshot_not_periodic_along_z_is_refused) {
  // A 2D file's slab (pbc "T T F") or any cell open along z cannot be continued as a 3D run.
  try {
    read_text<3>(
        "2\n"
        "Lattice=\"4 0 0 0 4 0 0 0 4\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T F\"\n"
        "H 1 1 0 0.5\n"
        "H 3 3 0 0.5\n",
        "open_z");
    BOOST_ERROR("a 3D read of a cell open along z was accepted");
  } catch (const sim::SnapshotError& e) {
    const std::string msg = e.what();
    BOOST_TEST(msg.find(":2: pbc=\"T T F\"") != std::string::npos, msg);
  }
}

BOOST_AUTO_TEST_CASE(a_2d_snapshot_is_a_slab_open_along_z_and_reads_back_as_2d) {
  const auto s = snapshot_of<2>({1.0, 1.4, 1.0, 1.4});
  const std::string text = sim::xyz_text<2>(s);
  const std::string comment = comment_line(text);
  BOOST_TEST(comment.find("pbc=\"T T F\"") != std::string::npos, comment);
  // Third cell vector (0, 0, 2 d_max) = (0, 0, 2.8).
  BOOST_TEST(comment.find(" 0 0 0 2.7999999999999998\"") != std::string::npos, comment);
  const auto r = read_text<2>(text, "slab");
  BOOST_TEST(r.diameter == s.diameter);
}

BOOST_AUTO_TEST_CASE(species_and_size_class_split_the_diameters_at_the_midpoint_of_their_range) {
  // Diameters 1, 1.2, 1.3, 2: midpoint 1.5, so classes 0, 0, 0, 1 and species H, H, H, He.
  const auto lines = particle_lines(sim::xyz_text<3>(snapshot_of<3>({1.0, 1.2, 1.3, 2.0})));
  const std::vector<std::string> species{"H", "H", "H", "He"};
  const std::vector<std::string> cls{"0", "0", "0", "1"};
  BOOST_TEST_REQUIRE(lines.size() == 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    std::istringstream ls(lines[i]);
    std::vector<std::string> f;
    for (std::string w; ls >> w;) f.push_back(w);
    BOOST_TEST_REQUIRE(f.size() == 6u, lines[i]);  // species x y z radius size_class
    BOOST_TEST(f[0] == species[i], lines[i]);
    BOOST_TEST(f[5] == cls[i], lines[i]);
  }
  // Equal sizes: one class.
  for (const auto& l : particle_lines(sim::xyz_text<2>(snapshot_of<2>({1.0, 1.0, 1.0})))) {
    BOOST_TEST(l.substr(0, 2) == "H ", l);
    BOOST_TEST(l.substr(l.size() - 2) == " 0", l);
  }
}

BOOST_AUTO_TEST_CASE(a_snapshot_without_velocities_has_no_velo_column_and_reads_back_at_rest) {
  const auto s = snapshot_of<2>({1.0, 1.4});
  const std::string text = sim::xyz_text<2>(s);
  BOOST_TEST(comment_line(text).find("velo") == std::string::npos, comment_line(text));
  const auto r = read_text<2>(text, "no_velo");
  for (const auto& v : r.velocity) BOOST_TEST(v.squaredNorm() == 0.0);
}

BOOST_AUTO_TEST_SUITE_END()
