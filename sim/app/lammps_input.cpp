#include "lammps_input.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "jamscale/sim/contact_law.hpp"
#include "number_format.hpp"

namespace jamscale::simapp {

namespace {

// More distinct diameters than this: one LAMMPS atom type (the pair list of e is left out).
constexpr std::size_t kMaxSpecies = 8;

}  // namespace

template <int D>
LammpsInput lammps_input(const sim::Snapshot<D>& s, const LammpsModel& m) {
  if (s.drag != 0.0) {
    throw std::invalid_argument("lammps_input: the system has a drag; gran/hooke has none");
  }
  const std::size_t n = s.diameter.size();
  if (s.position.size() != n || s.velocity.size() != n || s.mass.size() != n) {
    throw std::invalid_argument("lammps_input: needs positions, velocities and masses");
  }
  LammpsInput out;
  // Damping: one γ_n, matched to the pair of the smallest and the largest particle.
  const auto [lo, hi] = std::minmax_element(s.diameter.begin(), s.diameter.end());
  const double m_small = s.mass[lo - s.diameter.begin()], m_large = s.mass[hi - s.diameter.begin()];
  const double zeta = sim::LinearSpringDashpot::damping_ratio_for_restitution(m.restitution);
  const double m_star = m_small * m_large / (m_small + m_large);
  out.damping.matched_reduced_mass = m_star;
  out.damping.gamma_n = 2.0 * zeta * std::sqrt(m.stiffness / m_star);
  // Species: the distinct diameters (LAMMPS atom types), each with its mass.
  std::vector<double> species;
  for (double d : s.diameter) {
    if (std::find(species.begin(), species.end(), d) == species.end()) species.push_back(d);
  }
  std::sort(species.begin(), species.end());
  const bool typed = species.size() <= kMaxSpecies;
  std::vector<double> type_mass(species.size());
  if (typed) {
    std::vector<double>& mass = type_mass;
    for (std::size_t i = 0; i < n; ++i) {
      mass[std::find(species.begin(), species.end(), s.diameter[i]) - species.begin()] = s.mass[i];
    }
    for (std::size_t a = 0; a < species.size(); ++a) {
      for (std::size_t b = a; b < species.size(); ++b) {
        const double mij = mass[a] * mass[b] / (mass[a] + mass[b]);
        const sim::LinearSpringDashpot law{m.stiffness, out.damping.gamma_n * mij};
        out.damping.pairs.push_back({species[a], species[b], mij, law.restitution(mij)});
      }
    }
  }
  double total_mass = 0.0, solid = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    total_mass += s.mass[i];
    solid += D == 2 ? std::numbers::pi * s.diameter[i] * s.diameter[i] / 4
                    : std::numbers::pi * std::pow(s.diameter[i], 3) / 6;
  }
  const double lx = s.box.length(sim::kFlow), ly = s.box.length(sim::kGradient);
  const double lz = D == 3 ? s.box.length(2) : 1.0;
  const double xy = s.box.offset();
  const double phi = solid / s.box.volume();

  std::ostringstream data;
  data << "LAMMPS data file: " << m.source << "\n\n"
       << n << " atoms\n"
       << (typed ? species.size() : 1) << " atom types\n\n"
       << "0 " << exact_decimal(lx) << " xlo xhi\n"
       << "0 " << exact_decimal(ly) << " ylo yhi\n";
  if (D == 3) {
    data << "0 " << exact_decimal(lz) << " zlo zhi\n";
  } else {
    data << "-0.5 0.5 zlo zhi\n";
  }
  data << exact_decimal(xy) << " 0 0 xy xz yz\n\n";
  // atom_style sphere: id type diameter density x y z. LAMMPS sets m = ρ π d³/6 from the
  // density, in 2D too (29 Sep 2021, Debian 12; the input checks the total mass): the density
  // column is m_i/(π d_i³/6), so every mass is jamscale's (ρ π d²/4 for disks).
  data << "Atoms # sphere\n\n";
  for (std::size_t i = 0; i < n; ++i) {
    const double d = s.diameter[i];
    const std::size_t type =
        typed ? std::size_t(std::find(species.begin(), species.end(), d) - species.begin()) + 1 : 1;
    const sim::Vec<D>& r = s.position[i];
    // Into the triclinic cell: x − t y in [0, L_x) (y is in [0, L_y) already).
    double x = r[sim::kFlow], y = r[sim::kGradient];
    x -= std::floor((x - xy * y / ly) / lx) * lx;
    data << i + 1 << ' ' << type << ' ' << exact_decimal(d) << ' '
         << exact_decimal(s.mass[i] / (std::numbers::pi * d * d * d / 6)) << ' ' << exact_decimal(x)
         << ' ' << exact_decimal(y) << ' ' << (D == 3 ? exact_decimal(r[2]) : "0") << '\n';
  }
  data << "\nVelocities\n\n";
  for (std::size_t i = 0; i < n; ++i) {
    const sim::Vec<D>& v = s.velocity[i];
    data << i + 1 << ' ' << exact_decimal(v[sim::kFlow]) << ' ' << exact_decimal(v[sim::kGradient])
         << ' ' << (D == 3 ? exact_decimal(v[2]) : "0") << " 0 0 0\n";
  }
  out.data = data.str();

  std::ostringstream in;
  in << "# " << m.source << "\n"
     << "# N = " << n << ", phi = " << exact_decimal(phi) << ", k = " << exact_decimal(m.stiffness)
     << ", e = " << exact_decimal(m.restitution)
     << " (jamscale, every pair), dt = " << exact_decimal(m.dt)
     << ", shear rate = " << exact_decimal(m.shear_rate) << "\n";
  if (!m.per_pair_damping) {
    in << "# gran/hooke damping: F = -m_ij gamma_n v_n; gamma_n = 2 zeta sqrt(k/m*), zeta = "
       << exact_decimal(zeta) << ", m* = " << exact_decimal(m_star)
       << " (smallest with largest particle)\n";
    for (const auto& p : out.damping.pairs) {
      in << "#   e in LAMMPS of the pair d = " << p.diameter_i << ", " << p.diameter_j
         << " (m_ij = " << exact_decimal(p.reduced_mass) << "): " << exact_decimal(p.restitution)
         << "\n";
    }
  }
  in << "units lj\n"
     << "dimension " << D << "\n"
     << "boundary p p p\n"
     << "atom_style sphere\n"
     << "comm_modify vel yes\n"
     << "newton on\n"
     << "read_data data.lammps\n"
     << "variable jamscale_mass equal " << exact_decimal(total_mass) << "\n"
     << "variable mass_error equal abs(mass(all)/v_jamscale_mass-1)\n"
     << "print \"total mass ${jamscale_mass} (jamscale), relative difference ${mass_error}\"\n"
     << "if \"${mass_error} > 1e-12\" then \"print 'ERROR: masses differ from jamscale'\" \"quit "
        "3\"\n";
  if (m.per_pair_damping) {
    if (!typed) {
      throw std::invalid_argument("lammps_input: " + std::to_string(species.size()) +
                                  " distinct diameters; one dashpot per pair of atom types needs "
                                  "at most " +
                                  std::to_string(kMaxSpecies));
    }
    // F_n = k δ − η_ab v_n with η_ab = 2 ζ √(k m_ab) (damping velocity: η is the coefficient
    // itself), the same e for every pair as in jamscale; no tangential force (μ_s = 0).
    in << "# F_n = k delta - eta_ab v_n, eta_ab = 2 zeta sqrt(k m_ab): e = "
       << exact_decimal(m.restitution) << " for every pair (as jamscale)\n"
       << "pair_style granular\n";
    for (std::size_t a = 0; a < species.size(); ++a) {
      for (std::size_t b = a; b < species.size(); ++b) {
        const double ma = type_mass[a], mb = type_mass[b];
        const double eta = 2.0 * zeta * std::sqrt(m.stiffness * ma * mb / (ma + mb));
        in << "pair_coeff " << a + 1 << ' ' << b + 1 << " hooke " << exact_decimal(m.stiffness)
           << ' ' << exact_decimal(eta) << " damping velocity tangential linear_nohistory 0 0\n";
      }
    }
  } else {
    in << "# Kn Kt gamma_n gamma_t xmu dampflag: no tangential force\n"
       << "pair_style gran/hooke " << exact_decimal(m.stiffness) << " 0.0 "
       << exact_decimal(out.damping.gamma_n) << " 0.0 0.0 0\n"
       << "pair_coeff * *\n";
  }
  in << "neighbor " << exact_decimal(m.skin) << " bin\n"
     << "neigh_modify delay 0 every 1 check yes\n"
     << "timestep " << exact_decimal(m.dt) << "\n"
     << "fix integrate all nve/sphere\n"
     << "fix shear all deform 1 xy erate " << exact_decimal(m.shear_rate) << " remap v flip yes\n";
  if (D == 2) in << "fix plane all enforce2d\n";
  in << "# stress with the kinetic part relative to the affine flow (as jamscale's)\n"
     << "compute flow_temp all temp/deform\n"
     << "compute stress all pressure flow_temp\n"
     << "variable pressure equal "
     << (D == 2 ? "(c_stress[1]+c_stress[2])/2" : "(c_stress[1]+c_stress[2]+c_stress[3])/3") << "\n"
     << "variable shear_stress equal -c_stress[4]\n"
     << "thermo_style custom step time v_pressure v_shear_stress\n"
     << "thermo_modify norm no format float %.10g\n"
     << "thermo " << m.thermo_every << "\n";
  if (m.dump_every > 0) {
    // The dumps jamscale-analyze lammps reads: atoms (the box line has the tilt), the touching
    // pairs (cutoff radius: r < (d_i + d_j)/2; both computes loop over the same neighbour list, so
    // their rows are the same pairs in the same order) and the global stress.
    const std::string every = std::to_string(m.dump_every);
    in << "# dumps for jamscale-analyze lammps, every " << every << " steps\n"
       << "dump atoms all custom " << every << ' ' << LammpsDumpFiles::atoms
       << " id type diameter mass x y z vx vy vz\n"
       << "dump_modify atoms sort id format float %.17g\n"
       << "compute contact_ids all property/local patom1 patom2 cutoff radius\n"
       << "compute contact_force all pair/local dist force cutoff radius\n"
       << "dump contacts all local " << every << ' ' << LammpsDumpFiles::contacts
       << " c_contact_ids[1] c_contact_ids[2] c_contact_force[1] c_contact_force[2]\n"
       << "dump_modify contacts format float %.17g\n"
       << "fix stress_file all print " << every
       << " \"$(step) $(v_pressure:%.17g) $(v_shear_stress:%.17g)\" file "
       << LammpsDumpFiles::stress << " screen no title \"# step pressure shear_stress\"\n";
  }
  in << "run " << m.steps << "\n";
  out.input = in.str();
  return out;
}

template LammpsInput lammps_input<2>(const sim::Snapshot<2>&, const LammpsModel&);
template LammpsInput lammps_input<3>(const sim::Snapshot<3>&, const LammpsModel&);

}  // namespace jamscale::simapp
