#include "lammps_dump.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <utility>

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/observable_registry.hpp"
#include "jamscale/sim/observables.hpp"
#include "lammps_export.hpp"
#include "lammps_input.hpp"

namespace jamscale::simapp {

namespace {

// Line-by-line reading that names the file and line of whatever is wrong.
class LineReader {
 public:
  explicit LineReader(const std::filesystem::path& path) : path_(path), in_(path) {
    if (!in_) throw LammpsDumpError(path.string() + ": cannot be opened");
  }
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++line_;
    return true;
  }
  std::string need(const std::string& what) {
    std::string line;
    if (!next(line)) fail("ends where " + what + " was expected");
    return line;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw LammpsDumpError(path_.string() + ":" + std::to_string(line_) + ": " + what);
  }
  std::vector<double> numbers(const std::string& line, std::size_t count, const std::string& what) {
    std::istringstream s(line);
    std::vector<double> x;
    std::string w;
    while (s >> w) {
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(w, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != w.size()) fail(what + ": '" + w + "' is not a number");
      x.push_back(v);
    }
    if (x.size() != count) {
      fail(what + ": " + std::to_string(x.size()) + " numbers (expected " + std::to_string(count) +
           ")");
    }
    return x;
  }
  long integer(const std::string& line, const std::string& what) {
    const double v = numbers(line, 1, what)[0];
    if (v != std::floor(v) || v < 0) fail(what + ": '" + line + "' is not a whole number >= 0");
    return long(v);
  }
  void expect(const std::string& line, const std::string& head) {
    if (line.rfind(head, 0) != 0) fail("'" + line + "' (expected '" + head + "')");
  }

 private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::size_t line_ = 0;
};

// The header of one frame: ITEM: TIMESTEP, the count, the triclinic box, the column names.
struct FrameHead {
  long step = 0;
  std::size_t rows = 0;
  double lo[3]{}, length[3]{}, xy = 0;
  std::vector<std::string> columns;
};

bool read_head(LineReader& r, const std::string& count_item, FrameHead& h,
               const std::string& rows_item) {
  std::string line;
  if (!r.next(line)) return false;
  r.expect(line, "ITEM: TIMESTEP");
  h.step = r.integer(r.need("the timestep"), "timestep");
  r.expect(r.need(count_item), count_item);
  h.rows = std::size_t(r.integer(r.need("the count"), count_item));
  line = r.need("ITEM: BOX BOUNDS");
  r.expect(line, "ITEM: BOX BOUNDS xy xz yz");
  double b[3][3];
  for (int a = 0; a < 3; ++a) {
    const auto x = r.numbers(r.need("a box line"), 3, "box bounds (lo hi tilt)");
    for (int k = 0; k < 3; ++k) b[a][k] = x[k];
  }
  // The bounding box of the triclinic cell, back to its edges (LAMMPS Howto triclinic).
  const double xy = b[0][2], xz = b[1][2], yz = b[2][2];
  const double xlo = b[0][0] - std::min({0.0, xy, xz, xy + xz});
  const double xhi = b[0][1] - std::max({0.0, xy, xz, xy + xz});
  const double ylo = b[1][0] - std::min(0.0, yz), yhi = b[1][1] - std::max(0.0, yz);
  if (xz != 0.0 || yz != 0.0) r.fail("box tilts xz, yz must be 0 (jamscale shears in x along y)");
  h.lo[0] = xlo, h.lo[1] = ylo, h.lo[2] = b[2][0];
  h.length[0] = xhi - xlo, h.length[1] = yhi - ylo, h.length[2] = b[2][1] - b[2][0];
  h.xy = xy;
  line = r.need(rows_item);
  r.expect(line, rows_item);
  std::istringstream s(line.substr(rows_item.size()));
  h.columns.clear();
  for (std::string w; s >> w;) h.columns.push_back(w);
  return true;
}

std::size_t column(LineReader& r, const FrameHead& h, const std::string& name) {
  const auto it = std::find(h.columns.begin(), h.columns.end(), name);
  if (it == h.columns.end()) r.fail("no column '" + name + "' in the dump");
  return std::size_t(it - h.columns.begin());
}

// What the reader needs of jamscale-export.json beyond LammpsRunSeries.
struct ExportMeta {
  long dump_every = 0, steps = 0;
  double decorrelation_fraction = 0.0, correlation_max_strain = 0.0;
};

template <int D>
void read_frames(const std::filesystem::path& dir, LammpsRunSeries& out, const ExportMeta& meta) {
  const long dump_every = meta.dump_every;
  // ε_v as the runner's accumulator takes it: the averaged samples as time origins, lags up to
  // correlation_max_strain, error_blocks blocks of origins.
  const long frames = meta.steps / dump_every;
  const std::size_t averaged =
      frames >= long(out.first_averaged) ? std::size_t(frames) - out.first_averaged + 1 : 0;
  const bool decorrelation = meta.decorrelation_fraction > 0 && meta.correlation_max_strain > 0 &&
                             out.error_blocks > 0 && averaged > 0;
  sim::VelocityCorrelation correlation(
      std::max<std::size_t>(std::size_t(std::llround(meta.correlation_max_strain / out.every)), 1),
      std::max<std::size_t>(out.error_blocks, 1), averaged);
  LineReader atoms(dir / LammpsDumpFiles::atoms), contacts(dir / LammpsDumpFiles::contacts);
  // LAMMPS's global stress by step.
  std::map<long, std::pair<double, double>> stress;
  {
    LineReader r(dir / LammpsDumpFiles::stress);
    std::string line;
    while (r.next(line)) {
      if (line.empty() || line[0] == '#') continue;
      const auto x = r.numbers(line, 3, "step pressure shear_stress");
      stress[long(x[0])] = {x[1], x[2]};
    }
  }
  const std::size_t n = out.particles;
  FrameHead ha, hc;
  while (read_head(atoms, "ITEM: NUMBER OF ATOMS", ha, "ITEM: ATOMS")) {
    if (!read_head(contacts, "ITEM: NUMBER OF ENTRIES", hc, "ITEM: ENTRIES")) {
      contacts.fail("ends before the frame of step " + std::to_string(ha.step) + " of " +
                    LammpsDumpFiles::atoms);
    }
    if (hc.step != ha.step) {
      contacts.fail("step " + std::to_string(hc.step) + " where " + LammpsDumpFiles::atoms +
                    " has step " + std::to_string(ha.step));
    }
    if (ha.rows != n) {
      atoms.fail(std::to_string(ha.rows) + " atoms (the export has " + std::to_string(n) + ")");
    }
    const std::size_t cid = column(atoms, ha, "id"), cd = column(atoms, ha, "diameter"),
                      cm = column(atoms, ha, "mass");
    const char* names[3][2] = {{"x", "vx"}, {"y", "vy"}, {"z", "vz"}};
    std::size_t cx[3], cv[3];
    for (int a = 0; a < D; ++a) {
      cx[a] = column(atoms, ha, names[a][0]);
      cv[a] = column(atoms, ha, names[a][1]);
    }
    sim::Vec<D> lengths;
    for (int a = 0; a < D; ++a) lengths[a] = ha.length[a];
    sim::Snapshot<D> s;
    s.box = sim::LeesEdwardsBox<D>(lengths, 0.0, ha.xy);
    s.shear_rate = out.shear_rate;
    s.diameter.assign(n, 0.0);
    s.mass.assign(n, 0.0);
    s.position.assign(n, sim::Vec<D>::Zero());
    s.velocity.assign(n, sim::Vec<D>::Zero());
    std::vector<bool> seen(n, false);
    for (std::size_t k = 0; k < n; ++k) {
      const auto x = atoms.numbers(atoms.need("an atom"), ha.columns.size(), "atom row");
      const double id = x[cid];
      if (id < 1 || id > double(n) || id != std::floor(id) || seen[std::size_t(id) - 1]) {
        atoms.fail("atom id " + std::to_string(id) + " (expected each of 1.." + std::to_string(n) +
                   " once)");
      }
      const std::size_t i = std::size_t(id) - 1;
      seen[i] = true;
      s.diameter[i] = x[cd];
      s.mass[i] = x[cm];
      for (int a = 0; a < D; ++a) {
        s.position[i][a] = x[cx[a]] - ha.lo[a];
        s.velocity[i][a] = x[cv[a]];
      }
    }
    // The non-affine velocity, as the engine's (V − ε̇ y x̂), and the kinetic stress.
    s.nonaffine_velocity = s.velocity;
    for (std::size_t i = 0; i < n; ++i) {
      s.nonaffine_velocity[i][sim::kFlow] -= s.shear_rate * s.position[i][sim::kGradient];
      s.kinetic_stress += s.mass[i] * s.nonaffine_velocity[i] * s.nonaffine_velocity[i].transpose();
    }
    s.kinetic_stress /= s.box.volume();
    const std::size_t c1 = column(contacts, hc, "c_contact_ids[1]"),
                      c2 = column(contacts, hc, "c_contact_ids[2]"),
                      cf = column(contacts, hc, "c_contact_force[2]");
    std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
    const double d_small = *std::min_element(s.diameter.begin(), s.diameter.end());
    for (std::size_t k = 0; k < hc.rows; ++k) {
      const auto x = contacts.numbers(contacts.need("a contact"), hc.columns.size(), "contact row");
      const double a = x[c1], b = x[c2];
      if (a < 1 || b < 1 || a > double(n) || b > double(n) || a == b) {
        contacts.fail("contact between atoms " + std::to_string(a) + " and " + std::to_string(b) +
                      " (ids are 1.." + std::to_string(n) + ")");
      }
      sim::Contact<D> c;
      c.i = std::uint32_t(a) - 1;
      c.j = std::uint32_t(b) - 1;
      if (!pairs.insert({std::min(c.i, c.j), std::max(c.i, c.j)}).second) continue;
      c.branch = s.box.minimum_image(s.position[c.j] - s.position[c.i]);
      c.overlap = 0.5 * (s.diameter[c.i] + s.diameter[c.j]) - c.branch.norm();
      c.force = x[cf];
      s.max_overlap = std::max(s.max_overlap, c.overlap / d_small);
      s.contacts.push_back(c);
    }
    const long k = dump_every > 0 ? ha.step / dump_every : 0;
    if (ha.step == 0) continue;  // the initial state: the runner's samples start at k = 1
    s.strain = double(k) * out.every;
    auto o = sim::instantaneous_observables<D>(s);
    if (decorrelation && k >= long(out.first_averaged)) correlation.add_sample<D>(s);
    const auto st = stress.find(ha.step);
    if (st == stress.end()) {
      throw LammpsDumpError((dir / LammpsDumpFiles::stress).string() + ": no line for step " +
                            std::to_string(ha.step) + " (dumped in " + LammpsDumpFiles::atoms +
                            ")");
    }
    const double p_dumps = o["pressure"];
    o["pressure"] = st->second.first;
    o["shear_stress"] = st->second.second;
    o["mu"] = o["pressure"] > 0 ? o["shear_stress"] / o["pressure"] : std::nan("");
    if (o["pressure"] != 0.0) {
      out.stress_mismatch = std::max(out.stress_mismatch,
                                     std::abs(p_dumps - o["pressure"]) / std::abs(o["pressure"]));
    }
    out.steps.push_back(ha.step);
    out.strain.push_back(s.strain);
    for (const auto& [name, value] : o) out.series[name].push_back(value);
  }
  if (out.steps.empty()) {
    throw LammpsDumpError((dir / LammpsDumpFiles::atoms).string() +
                          ": no frame after step 0 (did LAMMPS run?)");
  }
  if (decorrelation) {
    auto strain = [&](const std::vector<double>& c) {
      const double lag = sim::VelocityCorrelation::crossing(c, meta.decorrelation_fraction);
      return lag >= 0 ? lag * out.every : std::nan("");
    };
    LammpsRunLevel ev{strain(correlation.correlation()), {}};
    for (std::size_t b = 0; b < correlation.blocks(); ++b) {
      ev.per_block.push_back(strain(correlation.block_correlation(b)));
    }
    out.run_level["velocity_decorrelation_strain"] = ev;
  }
}

}  // namespace

LammpsRunSeries read_lammps_run(const std::filesystem::path& dir) {
  const auto meta_path = dir / kLammpsExportMeta;
  std::ifstream in(meta_path);
  if (!in) {
    throw LammpsDumpError(meta_path.string() +
                          ": cannot be opened (the directory of jamscale-sim export --to lammps)");
  }
  LammpsRunSeries out;
  ExportMeta em;
  try {
    const auto meta = nlohmann::json::parse(in);
    out.dimension = meta.at("dimension").get<int>();
    out.particles = meta.at("particles").get<std::size_t>();
    out.shear_rate = meta.at("shear_rate").get<double>();
    out.every = meta.at("every").get<double>();
    out.transient = meta.at("transient").get<double>();
    out.error_blocks = meta.value("error_blocks", std::size_t(0));
    em.dump_every = meta.at("dump_every").get<long>();
    em.steps = meta.value("steps", 0L);
    em.decorrelation_fraction = meta.value("decorrelation_fraction", 0.0);
    em.correlation_max_strain = meta.value("correlation_max_strain", 0.0);
  } catch (const nlohmann::json::exception& e) {
    throw LammpsDumpError(meta_path.string() + ": " + e.what());
  }
  if ((out.dimension != 2 && out.dimension != 3) || out.particles == 0 || !(out.every > 0) ||
      em.dump_every < 1) {
    throw LammpsDumpError(meta_path.string() +
                          ": dimension must be 2 or 3, particles > 0, every > 0, dump_every >= 1");
  }
  out.first_averaged = std::size_t(std::floor(out.transient / out.every + 1e-9)) + 1;
  if (out.dimension == 2) {
    read_frames<2>(dir, out, em);
  } else {
    read_frames<3>(dir, out, em);
  }
  for (const auto& [name, values] : out.series) {
    LammpsEstimator e;
    if (const sim::ObservableSpec* spec = sim::find_observable(name)) {
      e.kind = sim::run_estimator_name(spec->estimator);
      e.weight = spec->weight;
      e.power = spec->power;
      e.held_by_drive = spec->at_zero_weight == sim::AtZeroWeight::kHeldByDrive;
    }
    out.estimators[name] = e;
  }
  return out;
}

}  // namespace jamscale::simapp
