// sim core against oracles and hand-computed cases: Lees–Edwards images, counter-based random
// numbers, particle generation, and the cell/Verlet list against the O(N²) pair finder.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <limits>
#include <set>

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/initial_state.hpp"
#include "jamscale/sim/scene.hpp"
#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/particles.hpp"
#include "jamscale/sim/rng.hpp"
#include "jamscale/sim/snapshot_io.hpp"

#include <filesystem>
#include <fstream>

namespace sim = jamscale::sim;
namespace tt = boost::test_tools;

namespace {
// Exact arithmetic on small binary fractions plus one rounding.
constexpr double kRoundOff = 1e-12;
}  // namespace

BOOST_AUTO_TEST_SUITE(core)

BOOST_AUTO_TEST_CASE(lees_edwards_image_across_the_top_is_shifted_by_the_offset) {
  // L = 10, strain 0.25: offset δ = 2.5. Particle i at (1, 9.5), j at (2, 0.5): j's image above
  // is at (2 + 2.5, 10.5); the minimum image r_ij = (3.5, 1).
  sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10), 0.25);
  BOOST_TEST(box.offset() == 2.5, tt::tolerance(kRoundOff));
  const sim::Vec<2> r = box.minimum_image(sim::Vec<2>(2, 0.5) - sim::Vec<2>(1, 9.5));
  BOOST_TEST(r[0] == 3.5, tt::tolerance(kRoundOff));
  BOOST_TEST(r[1] == 1.0, tt::tolerance(kRoundOff));
}

BOOST_AUTO_TEST_CASE(offset_is_kept_within_half_a_box_at_any_strain) {
  sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10));
  for (double g : {0.0, 0.49, 0.51, 1.0, 7.3, -3.2, 1e4 + 0.3}) {
    box.set_strain(g);
    BOOST_TEST(box.offset() >= -5.0);
    BOOST_TEST(box.offset() < 5.0);
    // Offset ≡ γ L_y modulo L_x.
    const double k = (g * 10 - box.offset()) / 10;
    BOOST_TEST(std::abs(k - std::round(k)) < 1e-9);
  }
}

BOOST_AUTO_TEST_CASE(an_offset_origin_carries_a_sheared_cell_to_strain_zero) {
  // A box started from a snapshot at offset 2.5 behaves as the original box at γ = 0.25 does.
  sim::LeesEdwardsBox<2> original(sim::Vec<2>(10, 10), 0.25);
  sim::LeesEdwardsBox<2> restarted(sim::Vec<2>(10, 10), 0.0, original.offset());
  for (double dg : {0.0, 0.1, 0.33, 1.7}) {
    original.set_strain(0.25 + dg);
    restarted.set_strain(dg);
    BOOST_TEST(restarted.offset() == original.offset(), tt::tolerance(kRoundOff));
  }
  // Rescaling (pressure control) scales the origin with the lengths.
  restarted.set_strain(0.0);
  restarted.scale(2.0);
  BOOST_TEST(restarted.offset() == 5.0, tt::tolerance(kRoundOff));
}

template <int D>
void snapshot_round_trip() {
  const auto d = sim::make_diameters(40, sim::Dispersity::kPolydisperse, 1.7, 3);
  sim::Snapshot<D> s;
  s.box = sim::box_for_packing_fraction<D>(d, 0.5);
  s.box.set_strain(0.37);  // a sheared cell: offset ≠ 0
  const auto p = sim::random_particles<D>(d, s.box, 1.0, 3);
  s.strain = 0.37;
  s.diameter = d;
  s.position = p.position;
  s.velocity.assign(d.size(), sim::Vec<D>::Constant(0.125));
  const auto file = std::filesystem::temp_directory_path() / ("jamscale_core_snapshot_" + std::to_string(D) + ".xyz");
  std::ofstream(file) << sim::xyz_text<D>(s);
  const auto r = sim::read_xyz<D>(file);
  std::filesystem::remove(file);
  // 17 significant digits: every double comes back exactly.
  BOOST_TEST(r.diameter == d);
  for (std::size_t i = 0; i < d.size(); ++i) {
    BOOST_TEST((r.position[i] == s.position[i]), "particle " << i);
    BOOST_TEST((r.velocity[i] == s.velocity[i]), "particle " << i);
  }
  BOOST_TEST((r.box.lengths() == s.box.lengths()));
  BOOST_TEST(r.box.strain() == 0.0);
  BOOST_TEST(r.box.offset() == s.box.offset());
  BOOST_TEST(r.strain == 0.37);
}

BOOST_AUTO_TEST_CASE(a_snapshot_reads_back_bit_for_bit_in_2d_and_3d) {
  snapshot_round_trip<2>();
  snapshot_round_trip<3>();
}

BOOST_AUTO_TEST_CASE(a_start_file_dilated_to_a_lower_packing_fraction_keeps_the_velocities_relative_to_the_flow) {
  // A snapshot at φ = 0.5 in a sheared cell, velocities u + ε̇ y x̂ with u = (0.1, −0.2) and
  // ε̇ = 0.5; a scene at φ = 0.4 with the same rate: positions and cell × (0.5/0.4)^{1/2}, the
  // fractional coordinates kept, and V − ε̇ y x̂ still u for every particle.
  const auto d = sim::make_diameters(40, sim::Dispersity::kBidisperse, 1.4, 3);
  sim::Snapshot<2> s;
  s.box = sim::box_for_packing_fraction<2>(d, 0.5);
  s.box.set_strain(0.2);
  const auto p = sim::random_particles<2>(d, s.box, 1.0, 3);
  s.diameter = d;
  s.position = p.position;
  const double rate = 0.5;
  for (const auto& r : s.position) s.velocity.push_back(sim::Vec<2>(0.1 + rate * r[1], -0.2));
  const auto dir = std::filesystem::temp_directory_path();
  const auto file = dir / "jamscale_core_dilation.xyz";
  std::ofstream(file) << sim::xyz_text<2>(s);
  const std::string scene = "[system]\ninitial = \"" + file.string() +
                            "\"\n[model]\nengine = \"overdamped-soft\"\n[drive]\ncontrol = \"volume\"\n"
                            "packing_fraction = 0.4\nshear_rate = 0.5\nstrain = 0.1\n";
  const auto start = sim::initial_state<2>(sim::parse_scene(scene, dir / "dilation.toml"));
  std::filesystem::remove(file);
  const double factor = std::sqrt(0.5 / 0.4);
  BOOST_TEST(sim::packing_fraction<2>(start.particles.diameter, start.box) == 0.4, tt::tolerance(1e-12));
  for (std::size_t i = 0; i < d.size(); ++i) {
    const auto& r = start.particles.position[i];
    BOOST_TEST(r[0] == factor * s.position[i][0], tt::tolerance(1e-12));
    BOOST_TEST(r[1] == factor * s.position[i][1], tt::tolerance(1e-12));
    const auto& v = start.particles.velocity[i];
    BOOST_TEST(v[0] - rate * r[1] == 0.1, tt::tolerance(1e-12));  // round-off of ε̇ y
    BOOST_TEST(v[1] == -0.2);
  }
}

BOOST_AUTO_TEST_CASE(malformed_snapshots_are_refused_with_file_and_line) {
  const auto file = std::filesystem::temp_directory_path() / "jamscale_core_bad.xyz";
  const struct {
    std::string text, says;
  } cases[] = {
      {"", ":1: empty file"},
      {"2\nProperties=pos:R:3:radius:R:1\n", ":2: no Lattice"},
      {"2\nLattice=\"4 1 0 0 4 0 0 0 4\" Properties=pos:R:3:radius:R:1\n", "not a Lees-Edwards cell"},
      {"2\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=pos:R:3\n", "needs pos and radius"},
      {"2\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=pos:R:3:radius:R:1\n1 1 0 0.5\n", ":4: file ends after 1 of 2"},
      {"2\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=pos:R:3:radius:R:1\n1 1 0 0.5\n2 2 1 0.5\n", ":4: z = 1 in a 2D state"},
      {"2\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=pos:R:3:radius:R:1\n1 1 0 0.5\n2 2 0 -1\n", ":4: particle 1 has a size <= 0"},
      {"2\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=pos:R:3:radius:R:1\n1 x 0 0.5\n2 2 0 1\n", ":3: column 2 'x' is not a number"},
      {"2\nLattice=\"4 0 0 0 4 0 0 0 4\" Properties=pos:R:3:radius:R:1\n1 1 0 0.5\n1e300 2 0 1\n", ":4: particle 1: a particle at"},
  };
  for (const auto& c : cases) {
    std::ofstream(file) << c.text;
    try {
      sim::read_xyz<2>(file);
      BOOST_ERROR("accepted: " << c.text);
    } catch (const sim::SnapshotError& e) {
      const std::string msg = e.what();
      BOOST_TEST(msg.find(file.string()) == 0u, msg);
      BOOST_TEST(msg.find(c.says) != std::string::npos, msg << " (expected '" << c.says << "')");
    }
  }
  std::filesystem::remove(file);
}

BOOST_AUTO_TEST_CASE(wrapping_through_the_top_shifts_x_back_by_the_offset) {
  sim::LeesEdwardsBox<3> box(sim::Vec<3>(10, 10, 10), 0.25);
  sim::Vec<3> r(1, 10.5, 3);
  BOOST_TEST(box.wrap(r) == 1);
  BOOST_TEST(r[0] == 10 - 1.5, tt::tolerance(kRoundOff));  // 1 − 2.5 + 10
  BOOST_TEST(r[1] == 0.5, tt::tolerance(kRoundOff));
  BOOST_TEST(r[2] == 3.0);
}

// A position 2^31 box lengths away (the crossings wrap() returns are an int; round_down's cast is
// undefined from 2^63) or a NaN is a blown-up state, refused as one; a position just inside that
// bound is wrapped.
BOOST_AUTO_TEST_CASE(wrapping_a_position_beyond_2_to_the_31_box_lengths_is_refused) {
  sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10), 0.25);
  for (const double x : {1e300, -4.6e156, 5.44894e+10, 10 * 0x1p31, -10 * 0x1p31, std::nan("")}) {
    for (int axis = 0; axis < 2; ++axis) {
      sim::Vec<2> r(1, 1);
      r[axis] = x;
      try {
        box.wrap(r);
        BOOST_ERROR("wrapped " << x << " along axis " << axis);
      } catch (const sim::EngineError& e) {
        BOOST_TEST((e.kind() == sim::EngineError::Kind::kUnstable));
        BOOST_TEST(std::string(e.what()).find("blown up") != std::string::npos, e.what());
      }
    }
  }
  sim::Vec<2> r(1, 10 * 0x1p30);  // 2^30 box lengths: wrapped into the box
  BOOST_TEST(box.wrap(r) == 1 << 30);
  BOOST_TEST((r[0] >= 0 && r[0] < 10 && r[1] >= 0 && r[1] < 10));
}

// A scale factor that is not finite and positive, or lengths it would make infinite, is a
// barostat that has blown up.
BOOST_AUTO_TEST_CASE(scaling_the_box_by_a_factor_that_is_not_finite_and_positive_is_refused) {
  for (const double factor : {0.0, -1.0, std::nan(""), HUGE_VAL, 1e308}) {
    sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10), 0.25);
    BOOST_CHECK_THROW(box.scale(factor), sim::EngineError);
    BOOST_TEST(box.length(0) == 10.0);  // refused before anything changed
  }
  sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10), 0.25);
  box.scale(1.5);
  BOOST_TEST(box.length(1) == 15.0);
}

// A particle just below y = 0 (by less than half an ulp of L_y) is wrapped to y = 0 without a
// crossing: y + L_y rounds to L_y, i.e. y = 0 of the image one up. Before, the x shift of the
// crossing stayed and the crossing was reported (a jump by the offset in one step; review r10).
BOOST_AUTO_TEST_CASE(wrapping_a_round_off_below_the_bottom_is_no_crossing) {
  sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10), 0.3);  // offset 3
  sim::Vec<2> r(1, -1e-17);
  BOOST_TEST(box.wrap(r) == 0);
  BOOST_TEST(r[0] == 1.0);
  BOOST_TEST(r[1] == 0.0);
  sim::Vec<2> real(1, -1e-3);  // a true crossing through the bottom: x shifted by the offset
  BOOST_TEST(real.y() < 0);
  BOOST_TEST(box.wrap(real) == -1);
  BOOST_TEST(real[0] == 4.0, tt::tolerance(kRoundOff));
  BOOST_TEST(real[1] == 10 - 1e-3, tt::tolerance(kRoundOff));
}

BOOST_AUTO_TEST_CASE(counter_rng_depends_only_on_its_keys) {
  sim::CounterRng a(7, sim::RngStream::kNoise, 3), b(7, sim::RngStream::kNoise, 3);
  sim::CounterRng other_particle(7, sim::RngStream::kNoise, 4), other_stream(7, sim::RngStream::kDiameters, 3);
  const auto x = a.next();
  BOOST_TEST(x == b.next());
  BOOST_TEST(x != other_particle.next());
  BOOST_TEST(x != other_stream.next());
  // Resuming from a stored counter reproduces the sequence.
  sim::CounterRng c(7, sim::RngStream::kNoise, 3);
  c.next();
  const auto second = c.next();
  sim::CounterRng resumed(7, sim::RngStream::kNoise, 3, 1);
  BOOST_TEST(resumed.next() == second);
  // Uniform numbers: mean of 1e5 draws within 5σ (σ = 1/√(12·1e5) ≈ 9e-4) of 1/2.
  double sum = 0;
  for (int k = 0; k < 100000; ++k) sum += a.uniform();
  BOOST_TEST(std::abs(sum / 1e5 - 0.5) < 5 * 9.2e-4);
}

BOOST_AUTO_TEST_CASE(bidisperse_mixture_is_exactly_half_small) {
  const auto d = sim::make_diameters(257, sim::Dispersity::kBidisperse, 1.4, 11);
  int small = 0;
  for (double x : d) small += x == 1.0;
  BOOST_TEST(small == 128);
  BOOST_TEST(sim::make_diameters(257, sim::Dispersity::kBidisperse, 1.4, 11) == d);
  BOOST_TEST(sim::make_diameters(257, sim::Dispersity::kBidisperse, 1.4, 12) != d);
}

BOOST_AUTO_TEST_CASE(box_for_packing_fraction_reproduces_phi) {
  const auto d = sim::make_diameters(100, sim::Dispersity::kPolydisperse, 1.4, 1);
  const auto box2 = sim::box_for_packing_fraction<2>(d, 0.8);
  BOOST_TEST(sim::packing_fraction<2>(d, box2) == 0.8, tt::tolerance(kRoundOff));
  const auto box3 = sim::box_for_packing_fraction<3>(d, 0.6);
  BOOST_TEST(sim::packing_fraction<3>(d, box3) == 0.6, tt::tolerance(kRoundOff));
}

BOOST_AUTO_TEST_CASE(branch_free_minimum_image_is_std_round_of_the_quotient_except_at_ties) {
  // minimum_image() takes n = round(dr · (1/L)) by the 1.5·2^52 addition: the same numbers as
  // the textbook dr − std::round(dr/L) L for every separation that is not half a box apart.
  sim::LeesEdwardsBox<3> box(sim::Vec<3>(7.3, 11.1, 5.9), 0.37);
  sim::CounterRng rng(11, sim::RngStream::kNoise, 0);
  int differ = 0;
  for (int k = 0; k < 20000; ++k) {
    sim::Vec<3> dr;
    for (int a = 0; a < 3; ++a) dr[a] = 3.0 * box.length(a) * (rng.uniform() - 0.5);
    sim::Vec<3> ref = dr;
    const double ny = std::round(ref[1] / box.length(1));
    ref[1] -= ny * box.length(1);
    ref[0] -= ny * box.offset();
    for (int a : {0, 2}) ref[a] -= std::round(ref[a] / box.length(a)) * box.length(a);
    differ += box.minimum_image(dr) != ref;
  }
  BOOST_TEST(differ == 0);
  // (A tie, half a box apart, may take either image: not asserted; the rounding's ties below.)
  BOOST_TEST(sim::box_detail::round_nearest_even(2.5) == 2.0);  // ties to even
  BOOST_TEST(sim::box_detail::round_nearest_even(-1.4999999) == -1.0);
  BOOST_TEST(sim::box_detail::round_nearest_even(-2.7) == -3.0);
}

template <int D>
void check_per_pair_ranges(int n, double phi, std::uint64_t seed) {
  // With set_pair_ranges() a pair is listed within its own d_ij + skin: after every build the
  // list is exactly the brute-force pairs within that range, and at every step it holds every
  // pair closer than d_ij (every contact), while listing fewer pairs than the uniform range.
  const double skin = 0.3;
  const auto d = sim::make_diameters(n, sim::Dispersity::kBidisperse, 1.4, seed);
  auto box = sim::box_for_packing_fraction<D>(d, phi);
  auto p = sim::random_particles<D>(d, box, 1.0, seed);
  sim::NeighborList<D> list(1.4, skin), uniform(1.4, skin);
  list.set_pair_ranges(d);
  sim::CounterRng rng(seed, sim::RngStream::kNoise, 0);
  auto within = [&](double extra) {
    std::vector<sim::Pair> out;
    for (const auto& pr : sim::brute_force_pairs<D>(p.position, box, 1.4 + skin)) {
      const double r = 0.5 * (d[pr.i] + d[pr.j]) + extra;
      if (box.minimum_image(p.position[pr.j] - p.position[pr.i]).squaredNorm() < r * r) {
        out.push_back(pr);
      }
    }
    return out;
  };
  std::size_t fewer = 0, builds = 0;
  for (int step = 0; step < 200; ++step) {
    box.set_strain(box.strain() + 0.0031);
    // Every third step the barostat's move: every length and position scaled by ~1 ± 1e-3.
    const double factor = step % 3 == 0 ? 1.0 + 2e-3 * (rng.uniform() - 0.5) : 1.0;
    if (factor != 1.0) box.scale(factor);
    for (auto& r : p.position) {
      r *= factor;
      for (int a = 0; a < D; ++a) r[a] += 0.01 * (rng.uniform() - 0.5);
      box.wrap(r);
    }
    if (list.update(p.position, box)) {
      ++builds;
      BOOST_TEST(list.pairs() == within(skin), "D=" << D << " step " << step);
      uniform.build(p.position, box);
      fewer += list.pairs().size() < uniform.pairs().size();
    }
    const std::set<sim::Pair> listed(list.pairs().begin(), list.pairs().end());
    for (const auto& pr : within(0.0)) {
      BOOST_TEST(listed.count(pr) == 1u, "D=" << D << " step " << step << ": contact (" << pr.i
                                              << "," << pr.j << ") not listed");
    }
  }
  BOOST_TEST(builds > 1u);
  BOOST_TEST(fewer == builds);
  BOOST_TEST(list.uses_cells() == (n > 100));  // the small case takes the all-pairs branch
  std::vector<double> too_large = d;
  too_large[0] = 1.5;  // above the cutoff 1.4: its pairs could be missed by the cells
  BOOST_CHECK_THROW(list.set_pair_ranges(too_large), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(per_pair_ranges_list_every_contact_and_fewer_pairs_2d) {
  check_per_pair_ranges<2>(250, 0.8, 3);
}

BOOST_AUTO_TEST_CASE(per_pair_ranges_list_every_contact_and_fewer_pairs_3d) {
  check_per_pair_ranges<3>(350, 0.6, 5);
}

BOOST_AUTO_TEST_CASE(per_pair_ranges_without_cells_list_every_contact_and_fewer_pairs) {
  check_per_pair_ranges<2>(12, 0.8, 7);  // fewer than 3 cells along an axis: all pairs filtered
}

template <int D>
void check_verlet_list_against_brute_force(int n, double phi, std::uint64_t seed) {
  const auto d = sim::make_diameters(n, sim::Dispersity::kBidisperse, 1.4, seed);
  auto box = sim::box_for_packing_fraction<D>(d, phi);
  auto p = sim::random_particles<D>(d, box, 1.0, seed);
  sim::NeighborList<D> list(1.4, 0.5);
  sim::CounterRng rng(seed, sim::RngStream::kNoise, 0);
  // Shear through many strains (offset wrapping), jiggle particles, and check the list holds
  // every pair within the cutoff at every step.
  for (int step = 0; step < 400; ++step) {
    box.set_strain(box.strain() + 0.0031);  // 1.24 in all: the offset wraps twice
    for (auto& r : p.position) {
      for (int a = 0; a < D; ++a) r[a] += 0.01 * (rng.uniform() - 0.5);
      box.wrap(r);
    }
    list.update(p.position, box);
    const auto truth = sim::brute_force_pairs<D>(p.position, box, list.cutoff());
    const std::set<sim::Pair> listed(list.pairs().begin(), list.pairs().end());
    for (const auto& pr : truth) {
      BOOST_TEST(listed.count(pr) == 1u, "D=" << D << " step " << step << ": pair (" << pr.i
                                              << "," << pr.j << ") missing at strain "
                                              << box.strain());
    }
  }
  BOOST_TEST(list.builds() > 1u);
  BOOST_TEST(list.builds() < 200u);  // the skin saves rebuilds
}

BOOST_AUTO_TEST_CASE(verlet_list_contains_every_pair_within_the_cutoff_2d) {
  check_verlet_list_against_brute_force<2>(250, 0.8, 3);
}

BOOST_AUTO_TEST_CASE(verlet_list_contains_every_pair_within_the_cutoff_3d) {
  check_verlet_list_against_brute_force<3>(350, 0.6, 5);
}

// update(position, box, travel, crossings) against update(position, box): the same pairs and the
// same rebuilds at every step, the travel bound being each step's largest displacement; and the
// separation change bound holds for every listed pair.
template <int D>
void check_travel_bound_skips_only_checks(int n, double phi, std::uint64_t seed) {
  const auto d = sim::make_diameters(n, sim::Dispersity::kBidisperse, 1.4, seed);
  auto box = sim::box_for_packing_fraction<D>(d, phi);
  auto p = sim::random_particles<D>(d, box, 1.0, seed);
  sim::NeighborList<D> checked(1.4, 0.5), bounded(1.4, 0.5);
  checked.set_pair_ranges(d);
  bounded.set_pair_ranges(d);
  sim::CounterRng rng(seed, sim::RngStream::kNoise, 0);
  int crossings = 0, below_skin = 0;
  std::uint64_t builds = 0;
  sim::VecArray<D> at_build;
  auto box_at_build = box;
  for (int step = 0; step < 600; ++step) {
    box.set_strain(box.strain() + 0.0007);
    double travel = 0.0;
    bool crossed = false;
    for (auto& r : p.position) {
      sim::Vec<D> dr;
      for (int a = 0; a < D; ++a) dr[a] = 0.01 * (rng.uniform() - 0.5);
      r += dr;
      travel = std::max(travel, dr.norm());
      crossed = box.wrap(r) != 0 || crossed;
    }
    crossings += crossed;
    checked.update(p.position, box);
    bounded.update(p.position, box, travel,
                   crossed ? sim::BoundaryCrossings::kSome : sim::BoundaryCrossings::kNone);
    BOOST_TEST(checked.builds() == bounded.builds(), "D=" << D << " step " << step);
    BOOST_TEST((checked.pairs() == bounded.pairs()), "D=" << D << " step " << step);
    if (bounded.builds() != builds) {
      builds = bounded.builds();
      at_build = p.position;
      box_at_build = box;
    }
    // Every overlapping pair (closer than its own d_ij) is listed.
    const std::set<sim::Pair> listed(bounded.pairs().begin(), bounded.pairs().end());
    for (const auto& q : sim::brute_force_pairs<D>(p.position, box, 1.4)) {
      const double contact = 0.5 * (d[q.i] + d[q.j]);
      if (box.minimum_image(p.position[q.j] - p.position[q.i]).norm() < contact) {
        BOOST_TEST(listed.count(q) == 1u, "D=" << D << " step " << step << ": (" << q.i << ","
                                                << q.j << ") overlaps, not listed");
      }
    }
    const double bound = bounded.separation_change_bound(box);
    for (const auto& q : bounded.pairs()) {
      const double now = box.minimum_image(p.position[q.j] - p.position[q.i]).norm();
      const double then = box_at_build.minimum_image(at_build[q.j] - at_build[q.i]).norm();
      BOOST_TEST(then - now <= bound, "D=" << D << " step " << step);
    }
    below_skin += bound < 0.5;  // the skin: the check over the particles is skipped
  }
  BOOST_TEST(below_skin > 100);
  BOOST_TEST(checked.builds() > 3u);
  BOOST_TEST(crossings > 0);  // the crossings' path (the bound gains s) ran too
}

BOOST_AUTO_TEST_CASE(a_travel_bound_gives_the_same_list_and_rebuilds_2d) {
  check_travel_bound_skips_only_checks<2>(250, 0.8, 3);
}

BOOST_AUTO_TEST_CASE(a_travel_bound_gives_the_same_list_and_rebuilds_3d) {
  check_travel_bound_skips_only_checks<3>(350, 0.6, 5);
}

// A strain that turns back: particle A crosses the sheared boundary at strain 0.04 (its x shifted
// by the offset, 0.4), then the strain returns to that of the build (s = 0). A keeps the shift
// and has come 0.38 closer to B, a pair not listed at the build: the travel path must check
// (the strain's path, 0.08, times L_y) and rebuild as the measured path does.
BOOST_AUTO_TEST_CASE(a_travel_bound_holds_when_the_strain_turns_back) {
  sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10));
  sim::VecArray<2> p{sim::Vec<2>(5, 9.99), sim::Vec<2>(0, 0)};
  sim::LeesEdwardsBox<2> ahead = box;
  ahead.set_strain(0.04);
  sim::Vec<2> crossed = p[0] + sim::Vec<2>(0, 0.02);
  BOOST_TEST(ahead.wrap(crossed) != 0);
  const double shift = crossed[0] - 5.0;  // ∓ 0.4, the offset at strain 0.04
  BOOST_TEST(std::abs(shift) == 0.4, tt::tolerance(1e-12));
  p[1] = sim::Vec<2>(5.0 + 4.0 * shift, 0.49);  // 1.68 from A's image at the build
  sim::NeighborList<2> checked(1.0, 0.5), bounded(1.0, 0.5);
  checked.build(p, box);
  bounded.build(p, box);
  BOOST_TEST(bounded.pairs().empty());
  const double then = box.minimum_image(p[1] - p[0]).norm();
  p[0] = crossed;  // strain 0.04: A crossed (it moved by 0.02)
  checked.update(p, ahead);
  bounded.update(p, ahead, 0.02, sim::BoundaryCrossings::kSome);
  BOOST_TEST(checked.builds() == 1u);  // 2 u + s = 0.44 < skin: no rebuild yet
  BOOST_TEST(bounded.builds() == 1u);
  checked.update(p, box);  // back at strain 0, A not moved
  bounded.update(p, box, 0.0, sim::BoundaryCrossings::kNone);
  const double now = box.minimum_image(p[1] - p[0]).norm();
  BOOST_TEST(then - now > 0.38);  // beyond 2 × travel + s = 0.04, the bound without the path
  BOOST_TEST(checked.builds() == 2u);  // measured u = 0.4: 2 u > skin
  BOOST_TEST(bounded.builds() == checked.builds());
  BOOST_TEST((bounded.pairs() == checked.pairs()));
  BOOST_TEST(bounded.pairs().size() == 1u);
}

BOOST_AUTO_TEST_CASE(small_boxes_use_all_pairs_and_too_small_boxes_are_refused) {
  const auto d = sim::make_diameters(10, sim::Dispersity::kMonodisperse, 1.0, 1);
  const auto box = sim::box_for_packing_fraction<2>(d, 0.55);  // L ≈ 3.78 < 3 cells of 1.3
  const auto p = sim::random_particles<2>(d, box, 1.0, 1);
  sim::NeighborList<2> list(1.0, 0.3);
  list.build(p.position, box);
  BOOST_TEST(!list.uses_cells());
  BOOST_TEST(list.pairs() == sim::brute_force_pairs<2>(p.position, box, 1.3));
  const auto tiny = sim::box_for_packing_fraction<2>(d, 0.9);  // L ≈ 2.95 < 2 × 1.6
  sim::NeighborList<2> wide(1.0, 0.6);
  BOOST_CHECK_THROW(wide.build(sim::random_particles<2>(d, tiny, 1.0, 1).position, tiny),
                    std::invalid_argument);
}

// A box of 10^6 ranges along each axis would take 10^12 cells: the grid is capped at 2^24 wider
// cells, which list the same pairs as all pairs do (a particle pair placed within range, the rest
// spread out).
BOOST_AUTO_TEST_CASE(a_huge_box_gets_a_capped_grid_of_wider_cells_with_the_same_pairs) {
  const sim::LeesEdwardsBox<2> box(sim::Vec<2>(1.3e6, 1.3e6));
  sim::VecArray<2> position;
  for (int k = 0; k < 16; ++k) position.push_back(sim::Vec<2>(8.1e4 * k + 0.5, 7.7e4 * k + 0.25));
  position.push_back(position[3] + sim::Vec<2>(0.9, 0.4));  // within 1.3 of particle 3
  sim::NeighborList<2> list(1.0, 0.3);
  list.build(position, box);
  BOOST_TEST(list.uses_cells());
  BOOST_TEST(list.pairs() == sim::brute_force_pairs<2>(position, box, 1.3));
  BOOST_TEST(list.pairs().size() == 1u);
}

BOOST_AUTO_TEST_SUITE_END()
