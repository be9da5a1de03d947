#include "jamscale/sim/snapshot_io.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace jamscale::sim {

namespace {

// The species written for a size class. ASE takes the species column as chemical symbols and
// refuses anything else; OVITO takes any name as a particle type. H and He are real symbols that
// both read; the physical size is the radius column, the species only a label.
constexpr const char* kSpecies[] = {"H", "He"};

// Size class of a diameter: 0 below the midpoint of the smallest and largest diameter of the
// snapshot, 1 above it (bidisperse: small and large; polydisperse: the two halves of the range;
// monodisperse: all 0).
int size_class(double diameter, double d_min, double d_max) {
  return d_max > d_min && diameter > 0.5 * (d_min + d_max) ? 1 : 0;
}

}  // namespace

template <int D>
std::string xyz_text(const Snapshot<D>& s) {
  const std::size_t n = s.position.size();
  assert(n > 0 && s.diameter.size() == n);
  assert(s.velocity.empty() || s.velocity.size() == n);
  std::ostringstream out;
  // 17 significant digits round-trip a double: a run restarted from it sees the same state.
  out << std::setprecision(17);
  const auto& L = s.box.lengths();
  const auto [d_min, d_max] = std::minmax_element(s.diameter.begin(), s.diameter.end());
  assert(*d_min > 0);
  // 2D: the third cell vector is (0, 0, 2 d_max), not periodic (pbc "T T F"), with every z = 0:
  // readers that need a non-degenerate 3D cell (ASE, OVITO) get a slab one particle thick.
  const double lz = D == 3 ? L[2] : 2.0 * *d_max;
  const bool velocities = !s.velocity.empty();
  out << n << "\n"
      << "Lattice=\"" << L[0] << " 0 0 " << s.box.offset() << " " << L[1] << " 0 0 0 " << lz
      << "\" Properties=species:S:1:pos:R:3:radius:R:1:size_class:I:1"
      << (velocities ? ":velo:R:3" : "") << " Strain=" << s.strain << " Time=" << s.time
      << (D == 3 ? " pbc=\"T T T\"" : " pbc=\"T T F\"") << "\n";
  for (std::size_t i = 0; i < n; ++i) {
    const int c = size_class(s.diameter[i], *d_min, *d_max);
    out << kSpecies[c];
    for (int a = 0; a < 3; ++a) out << ' ' << (a < D ? s.position[i][a] : 0.0);
    out << ' ' << 0.5 * s.diameter[i] << ' ' << c;
    if (velocities) {
      for (int a = 0; a < 3; ++a) out << ' ' << (a < D ? s.velocity[i][a] : 0.0);
    }
    out << '\n';
  }
  return out.str();
}

namespace {

// The value of key=... or key="..." in an extended-XYZ comment line, or "" when absent.
std::string comment_value(const std::string& line, const std::string& key) {
  for (std::size_t at = line.find(key + "="); at != std::string::npos;
       at = line.find(key + "=", at + 1)) {
    if (at > 0 && line[at - 1] != ' ' && line[at - 1] != '\t') continue;
    std::size_t b = at + key.size() + 1;
    if (b < line.size() && line[b] == '"') {
      const std::size_t e = line.find('"', b + 1);
      return e == std::string::npos ? std::string() : line.substr(b + 1, e - b - 1);
    }
    const std::size_t e = line.find_first_of(" \t", b);
    return line.substr(b, e == std::string::npos ? std::string::npos : e - b);
  }
  return {};
}

}  // namespace

template <int D>
SnapshotState<D> read_xyz(const std::filesystem::path& file) {
  std::ifstream in(file);
  const std::string f = file.string();
  if (!in) throw SnapshotError(f + ": cannot be read");
  auto fail = [&](int line, const std::string& what) -> SnapshotError {
    return SnapshotError(f + ":" + std::to_string(line) + ": " + what);
  };
  std::string line;
  if (!std::getline(in, line)) throw fail(1, "empty file (expected the particle count)");
  long long n = -1;
  {
    std::istringstream ls(line);
    if (!(ls >> n) || n < 2) throw fail(1, "expected a particle count >= 2, found '" + line + "'");
  }
  if (!std::getline(in, line))
    throw fail(2, "missing the comment line (Lattice=..., Properties=...)");
  const std::string lattice = comment_value(line, "Lattice");
  const std::string props = comment_value(line, "Properties");
  if (lattice.empty()) throw fail(2, "no Lattice=\"...\" (the cell is needed to continue a run)");
  if (props.empty()) throw fail(2, "no Properties=... (needs pos and radius or diameter)");
  double h[9];
  {
    std::istringstream ls(lattice);
    for (double& x : h) {
      if (!(ls >> x) || !std::isfinite(x)) throw fail(2, "Lattice needs nine finite numbers");
    }
  }
  // a = (Lx, 0, 0), b = (δ, Ly, 0), c = (0, 0, Lz): anything else is not a Lees–Edwards cell.
  const double scale = std::max({std::abs(h[0]), std::abs(h[4]), std::abs(h[8])});
  const double zero = 1e-12 * scale;
  if (std::abs(h[1]) > zero || std::abs(h[2]) > zero || std::abs(h[5]) > zero ||
      std::abs(h[6]) > zero || std::abs(h[7]) > zero || !(h[0] > 0) || !(h[4] > 0) || !(h[8] > 0)) {
    throw fail(2,
               "Lattice is not a Lees-Edwards cell (expected \"Lx 0 0 offset Ly 0 0 0 Lz\" with "
               "lengths > 0)");
  }
  // pbc="T T T" (3D) or "T T F" (2D; files of earlier builds say "T T T"): a run continues in a
  // cell periodic in its first D axes, so a file that says otherwise is not one to continue from.
  // Absent, extended XYZ means periodic along every Lattice vector.
  if (const std::string pbc = comment_value(line, "pbc"); !pbc.empty()) {
    std::istringstream ls(pbc);
    std::string flag;
    for (int a = 0; a < D; ++a) {
      if (!(ls >> flag) || (flag != "T" && flag != "True")) {
        throw fail(2, "pbc=\"" + pbc + "\": a " + std::to_string(D) +
                          "D state needs a cell periodic along its first " + std::to_string(D) +
                          " axes");
      }
    }
  }
  // Column layout from Properties=name:type:count:...
  int col = 0, pos = -1, radius = -1, diameter = -1, velo = -1;
  {
    std::vector<std::string> parts;
    std::stringstream ps(props);
    for (std::string p; std::getline(ps, p, ':');) parts.push_back(p);
    if (parts.size() % 3 != 0) throw fail(2, "Properties must be name:type:count triples");
    for (std::size_t k = 0; k < parts.size(); k += 3) {
      int count = 0;
      try {
        count = std::stoi(parts[k + 2]);
      } catch (const std::exception&) {
        throw fail(2, "Properties: bad count '" + parts[k + 2] + "' for " + parts[k]);
      }
      if (parts[k] == "pos") pos = col;
      if (parts[k] == "radius") radius = col;
      if (parts[k] == "diameter") diameter = col;
      if (parts[k] == "velo") velo = col;
      if ((parts[k] == "pos" || parts[k] == "velo") && count != 3) {
        throw fail(2, "Properties: " + parts[k] + " must have 3 components");
      }
      col += count;
    }
  }
  if (pos < 0 || (radius < 0 && diameter < 0)) {
    throw fail(2, "Properties needs pos and radius (or diameter)");
  }
  Vec<D> lengths;
  for (int a = 0; a < D; ++a) lengths[a] = h[4 * a];
  SnapshotState<D> s;
  s.box = LeesEdwardsBox<D>(lengths, 0.0, h[3]);
  if (const std::string st = comment_value(line, "Strain"); !st.empty()) {
    try {
      s.strain = std::stod(st);
    } catch (const std::exception&) {
      throw fail(2, "Strain= '" + st + "' is not a number");
    }
  }
  s.position.resize(n);
  s.velocity.assign(n, Vec<D>::Zero());
  s.diameter.resize(n);
  std::vector<std::string> fields;
  for (long long i = 0; i < n; ++i) {
    const int ln = int(i) + 3;
    if (!std::getline(in, line)) {
      throw fail(
          ln, "file ends after " + std::to_string(i) + " of " + std::to_string(n) + " particles");
    }
    fields.clear();
    std::istringstream ls(line);
    for (std::string w; ls >> w;) fields.push_back(w);
    if (int(fields.size()) < col) {
      throw fail(ln, "expected " + std::to_string(col) + " columns, found " +
                         std::to_string(fields.size()));
    }
    auto num = [&](int c) {
      double x = 0;
      try {
        std::size_t used = 0;
        x = std::stod(fields[c], &used);
        if (used != fields[c].size()) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        throw fail(ln, "column " + std::to_string(c + 1) + " '" + fields[c] + "' is not a number");
      }
      if (!std::isfinite(x)) throw fail(ln, "column " + std::to_string(c + 1) + " is not finite");
      return x;
    };
    for (int a = 0; a < D; ++a) s.position[i][a] = num(pos + a);
    if (D == 2 && num(pos + 2) != 0.0) throw fail(ln, "z = " + fields[pos + 2] + " in a 2D state");
    if (velo >= 0) {
      for (int a = 0; a < D; ++a) s.velocity[i][a] = num(velo + a);
    }
    s.diameter[i] = radius >= 0 ? 2.0 * num(radius) : num(diameter);
    if (!(s.diameter[i] > 0)) throw fail(ln, "particle " + std::to_string(i) + " has a size <= 0");
    try {
      s.box.wrap(s.position[i]);
    } catch (const EngineError& e) {  // a position 2^31 box lengths away (box.hpp)
      throw fail(ln, std::string("particle ") + std::to_string(i) + ": " + e.what());
    }
  }
  return s;
}

template std::string xyz_text<2>(const Snapshot<2>&);
template std::string xyz_text<3>(const Snapshot<3>&);
template SnapshotState<2> read_xyz<2>(const std::filesystem::path&);
template SnapshotState<3> read_xyz<3>(const std::filesystem::path&);

}  // namespace jamscale::sim
