// Contact classes: the buckler rule on hand-built networks (2D and 3D); the response rule on soft
// FIRE packings just above jamming — the response opens its contact by one and keeps the others
// closed, the classes partition the contacts, the extent's distribution is bimodal — and the two
// rules compared. A disabled case times the response rule against N′ (run by hand).
#include "force_network/contact_classes.hpp"

#include <boost/test/unit_test.hpp>
#include <chrono>
#include <cmath>
#include <vector>

#include "force_network/appendix_c.hpp"
#include "force_network/force_network.hpp"
#include "force_network/tests/networks.hpp"

namespace sim = jamscale::sim;
namespace fx = network_fixtures;

namespace {

using Class = sim::ContactClass;

/// K4 on particles 0–3 plus particle 4 touching 0 and 1: contacts per particle 4, 4, 3, 3, 2.
/// Branches from the positions (the buckler rule reads only the counts).
template <int D>
sim::ContactNetwork<D> k4_with_a_tail() {
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs = {
      {0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}, {0, 4}, {1, 4}};
  sim::VecArray<D> x(5, sim::Vec<D>::Zero());
  for (std::size_t q = 0; q < 5; ++q) x[q][0] = double(q), x[q][1] = double(q * q % 3);
  std::vector<sim::Contact<D>> contacts;
  for (const auto& [i, j] : pairs) contacts.push_back({i, j, x[j] - x[i], 1.0, 0.0});
  return sim::contact_network<D>(5, contacts, sim::RattlerRule::kKeep);
}

// FIRE's residual on the largest net force of the fixture packings (as in nnls_test).
constexpr double kFireResidual = 1e-14;

/// The isostatic networks among the fixture packings of n particles with the given seeds.
template <int D>
std::vector<sim::ContactNetwork<D>> isostatic_packings(std::size_t n, std::uint64_t first,
                                                       std::uint64_t last, double resolution) {
  std::vector<sim::ContactNetwork<D>> out;
  for (std::uint64_t seed = first; seed <= last; ++seed) {
    const auto p = fx::packing_near_jamming<D>(n, seed, resolution, kFireResidual);
    auto net = sim::contact_network<D>(p.box, p.position, p.contacts);
    if (net.particles > 1 && net.contacts() == D * (net.particles - 1) + 1) {
      out.push_back(std::move(net));
    }
  }
  return out;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(contact_classes)

BOOST_AUTO_TEST_CASE(buckler_rule_marks_the_contacts_of_particles_with_d_plus_one_contacts) {
  // 2D: bucklers have 3 contacts, particles 2 and 3: their five contacts are localized; (0,1),
  // (0,4), (1,4) join particles with 4, 4, 2 contacts and are extended.
  const auto net2 = k4_with_a_tail<2>();
  const auto z = sim::contacts_per_particle<2>(net2);
  BOOST_TEST((z == std::vector<std::size_t>{4, 4, 3, 3, 2}));
  const std::vector<Class> want2 = {Class::kExtended,  Class::kLocalized, Class::kLocalized,
                                    Class::kLocalized, Class::kLocalized, Class::kLocalized,
                                    Class::kExtended,  Class::kExtended};
  BOOST_TEST((sim::buckler_classes<2>(net2) == want2));
  // 3D: bucklers have 4 contacts, particles 0 and 1: every contact but (2,3) touches one.
  const auto net3 = k4_with_a_tail<3>();
  std::vector<Class> want3(8, Class::kLocalized);
  want3[5] = Class::kExtended;
  BOOST_TEST((sim::buckler_classes<3>(net3) == want3));
}

BOOST_AUTO_TEST_CASE(lattices_are_refused_by_the_response_rule) {
  // The triangular lattice: 6 contacts per disk, far above isostatic: not classified.
  const auto tri = fx::triangular_lattice(4, 4);
  const auto hyper = sim::contact_network<2>(tri.box, tri.position, tri.contacts);
  const auto r = sim::response_classes<2>(hyper);
  BOOST_TEST((r.status == sim::ResponseStatus::kNotIsostatic));
  BOOST_TEST(r.message.find("not isostatic") != std::string::npos, r.message);
  BOOST_TEST(r.classes.empty());
  BOOST_CHECK_THROW(sim::opening_response<2>(hyper, 0), std::invalid_argument);
  // The 4 × 4 square lattice has the count of a shear-jammed packing (N_c = 32 = 2·15 + 2) but
  // its rows and columns slide freely: E is singular. No bucklers (4 contacts, D + 1 = 3).
  const auto sq = fx::cubic_lattice<2>(4);
  const auto floppy = sim::contact_network<2>(sq.box, sq.position, sq.contacts);
  BOOST_TEST((sim::response_classes<2>(floppy).status == sim::ResponseStatus::kSingular));
  const auto b = sim::buckler_classes<2>(floppy);
  BOOST_TEST(std::count(b.begin(), b.end(), Class::kLocalized) == 0);
}

namespace {
// The response is a linear solve with E (entries ≤ 1 in size) of condition number ~ N_c^2 at
// most on these packings: its residual on the unit right-hand side stays at round-off ×
// conditioning, far under the brief's bound of 1e-10.
constexpr double kClosed = 1e-10;
// Seeds 1–6 of 32 disks: all isostatic at the fixture's resolution (measured: 6 of 6).
constexpr std::size_t kDisks = 32;
}  // namespace

namespace {
template <int D>
void check_opening_responses(std::size_t n, std::uint64_t seeds) {
  const auto nets = isostatic_packings<D>(n, 1, seeds, 1e-4);
  BOOST_TEST_REQUIRE(nets.size() >= 2u);
  double worst = 0.0, worst_virtual_work = 0.0;
  for (const auto& net : nets) {
    const Eigen::SparseMatrix<double> s = sim::equilibrium_matrix<D>(net);
    const auto all = sim::response_classes<D>(net);
    BOOST_TEST_REQUIRE((all.status == sim::ResponseStatus::kSolved), all.message);
    BOOST_TEST((all.freedom == sim::BoxFreedom::kVolume));
    BOOST_TEST(all.residual <= kClosed);
    // Virtual work: the dilation of each response is its contact's hard force over ⟨f|r⟩.
    const auto hard = sim::isostatic_forces(sim::self_stress_spqr(s, D).basis).f;
    const Eigen::VectorXd eps = Eigen::Map<const Eigen::VectorXd>(all.dilation.data(), hard.size());
    const double virtual_work =
        (eps * hard.dot(net.r) - hard).cwiseAbs().maxCoeff() / hard.cwiseAbs().maxCoeff();
    BOOST_TEST(virtual_work <= kClosed);
    worst_virtual_work = std::max(worst_virtual_work, virtual_work);
    for (std::size_t c = 0; c < net.contacts(); c += 7) {
      const auto resp = sim::opening_response<D>(net, c);
      // The gaps, recomputed from the field: S δR + ε |r⟩ (the mean translation is in ker S).
      Eigen::VectorXd dr(D * Eigen::Index(net.particles));
      for (std::size_t q = 0; q < net.particles; ++q)
        dr.segment<D>(D * Eigen::Index(q)) = resp.displacement[q];
      Eigen::VectorXd gap = s * dr + resp.dilation * net.r;
      BOOST_TEST(std::abs(gap[Eigen::Index(c)] - 1.0) <= kClosed);
      gap[Eigen::Index(c)] = 0.0;
      BOOST_TEST(gap.norm() <= kClosed, "||S_{-c} dR|| = " << gap.norm() << " at contact " << c);
      worst = std::max(worst, gap.norm());
      // Mean translation removed.
      sim::Vec<D> mean = sim::Vec<D>::Zero();
      for (const auto& d : resp.displacement) mean += d;
      BOOST_TEST(mean.norm() <= kClosed * double(net.particles));
      // The volume opens it: an isostatic packing cannot open a contact at fixed box.
      BOOST_TEST(resp.dilation != 0.0);
    }
  }
  BOOST_TEST_MESSAGE(D << "D: " << nets.size() << " isostatic packings, largest ||S_{-c} dR|| "
                       << worst << ", largest |eps_c <f|r> - f_c| / max f " << worst_virtual_work);
}
}  // namespace

BOOST_AUTO_TEST_CASE(response_opens_its_contact_by_one_and_keeps_the_others_closed_2d) {
  check_opening_responses<2>(kDisks, 6);
}

BOOST_AUTO_TEST_CASE(response_opens_its_contact_by_one_and_keeps_the_others_closed_3d) {
  check_opening_responses<3>(24, 4);  // 24 spheres as in appendix_c_test
}

BOOST_AUTO_TEST_CASE(one_contact_more_than_isostatic_adds_the_shear_and_still_closes_the_others) {
  // An isostatic 32-disk packing plus its narrowest open gap between two backbone disks as a
  // contact: N_c = D(N′−1) + 2, the count of a shear-jammed packing; the rule adds the shear.
  auto p = fx::packing_near_jamming<2>(kDisks, 1, 1e-4, kFireResidual);
  const auto iso = sim::contact_network<2>(p.box, p.position, p.contacts);
  BOOST_TEST_REQUIRE(iso.contacts() == 2 * (iso.particles - 1) + 1);
  std::pair<double, sim::Contact<2>> narrowest{1e300, {0, 0, sim::Vec<2>::Zero(), 0.0, 0.0}};
  for (std::size_t a = 0; a < iso.particles; ++a) {
    for (std::size_t b = a + 1; b < iso.particles; ++b) {
      const std::uint32_t i = iso.particle[a], j = iso.particle[b];
      const sim::Vec<2> r = p.box.minimum_image(p.position[j] - p.position[i]);
      const double gap = r.norm() - 0.5 * (p.diameter[i] + p.diameter[j]);
      if (gap > 0.0 && gap < narrowest.first) narrowest = {gap, {i, j, r, 0.0, -gap}};
    }
  }
  p.contacts.push_back(narrowest.second);
  const auto net = sim::contact_network<2>(p.box, p.position, p.contacts);
  BOOST_TEST_REQUIRE(net.contacts() == 2 * (net.particles - 1) + 2);
  const auto all = sim::response_classes<2>(net);
  BOOST_TEST_REQUIRE((all.status == sim::ResponseStatus::kSolved), all.message);
  BOOST_TEST((all.freedom == sim::BoxFreedom::kVolumeAndShear));
  BOOST_TEST(all.residual <= kClosed);
  const Eigen::SparseMatrix<double> s = sim::equilibrium_matrix<2>(net);
  for (std::size_t c = 0; c < net.contacts(); c += 5) {
    const auto resp = sim::opening_response<2>(net, c);
    Eigen::VectorXd dr(2 * Eigen::Index(net.particles));
    for (std::size_t q = 0; q < net.particles; ++q) {
      dr.segment<2>(2 * Eigen::Index(q)) = resp.displacement[q];
    }
    Eigen::VectorXd gap = s * dr + resp.dilation * net.r + resp.shear * net.l;
    gap[Eigen::Index(c)] -= 1.0;
    BOOST_TEST(gap.norm() <= kClosed, "contact " << c << ": " << gap.norm());
  }
}

BOOST_AUTO_TEST_CASE(classes_partition_the_contacts_and_localized_responses_sit_on_bucklers) {
  const auto nets = isostatic_packings<2>(kDisks, 1, 6, 1e-4);
  std::size_t response_localized = 0, also_buckler = 0, buckler_localized = 0, contacts = 0;
  for (const auto& net : nets) {
    const auto r = sim::response_classes<2>(net);
    const auto b = sim::buckler_classes<2>(net);
    BOOST_TEST(r.classes.size() == net.contacts());
    BOOST_TEST(r.pair_fraction.size() == net.contacts());
    BOOST_TEST(b.size() == net.contacts());
    for (std::size_t c = 0; c < net.contacts(); ++c) {
      const double n_eff = r.participation[c] * double(net.particles);
      BOOST_TEST((r.classes[c] == Class::kLocalized) == (n_eff < std::sqrt(double(net.particles))));
      BOOST_TEST(r.pair_fraction[c] >= 0.0);
      BOOST_TEST(r.pair_fraction[c] <= 1.0 + 1e-12);
      BOOST_TEST(r.participation[c] > 0.0);
      response_localized += r.classes[c] == Class::kLocalized;
      buckler_localized += b[c] == Class::kLocalized;
      also_buckler += r.classes[c] == Class::kLocalized && b[c] == Class::kLocalized;
    }
    contacts += net.contacts();
  }
  BOOST_TEST_MESSAGE(contacts << " contacts: " << buckler_localized << " buckler-localized, "
                              << response_localized << " response-localized, " << also_buckler
                              << " both");
  // Both classes are populated by both rules…
  BOOST_TEST(response_localized > 0u);
  BOOST_TEST(response_localized < contacts);
  BOOST_TEST(buckler_localized > 0u);
  BOOST_TEST(buckler_localized < contacts);
  // … and a localized response is far likelier on a buckler's contact (a particle with D + 1
  // contacts is the one that can move nearly alone): measured 35/169 (21 %) of buckler contacts
  // against 11/187 (6 %) of the others; a factor 2 between the two leaves room for the seeds.
  const double on_bucklers = double(also_buckler) / double(buckler_localized);
  const double on_others =
      double(response_localized - also_buckler) / double(contacts - buckler_localized);
  BOOST_TEST(on_bucklers > 2.0 * on_others);
}

// The response rule's cost (one factorization, N_c solves) and the extent's distribution against
// N′ (not a test: run by hand,
//   sim_force_network_contact_classes_test --run_test=contact_classes/response_rule_timing
//   --log_level=message).
BOOST_AUTO_TEST_CASE(response_rule_timing, *boost::unit_test::disabled()) {
  for (std::size_t n : {64, 256, 1024}) {
    std::size_t packings = 0;
    const std::size_t wanted = n >= 1024 ? 1 : 2;  // a 1024-disk packing takes minutes
    for (std::uint64_t seed = 1; seed <= 8 && packings < wanted; ++seed) {
      const auto nets = isostatic_packings<2>(n, seed, seed, 1e-4);
      if (nets.empty()) continue;
      ++packings;
      const auto& net = nets.front();
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = sim::response_classes<2>(net);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto b = sim::buckler_classes<2>(net);
      int hist[10] = {0};
      for (double pr : r.participation) {
        const double t = std::log(pr * double(net.particles)) / std::log(double(net.particles));
        ++hist[std::clamp(int(t * 10), 0, 9)];
      }
      std::ostringstream h;
      for (int k : hist) h << k << " ";
      BOOST_TEST_MESSAGE(
          "N' " << net.particles << " N_c " << net.contacts() << ": " << seconds << " s, residual "
                << r.residual << ", "
                << std::count(r.classes.begin(), r.classes.end(), Class::kLocalized)
                << " response-localized, " << std::count(b.begin(), b.end(), Class::kLocalized)
                << " buckler-localized, agreement " << sim::classification_agreement(r.classes, b)
                << ", ln N_eff / ln N' histogram by 0.1: " << h.str());
    }
  }
}

// The extent's distribution and the two rules' agreement, on the 2D fixture packings of 64 and
// 256 disks (not a test: run by hand like response_rule_timing). t = ln N_eff / ln N′ in bins of
// 0.1, for weak contacts (f < ⟨f⟩/10) of bucklers, weak contacts of others, and all contacts.
BOOST_AUTO_TEST_CASE(response_rule_survey, *boost::unit_test::disabled()) {
  for (std::size_t n : {64, 256}) {
    const auto nets = isostatic_packings<2>(n, 1, n == 64 ? 24 : 12, 1e-4);
    enum { kWeakBuckler, kWeakOther, kAll, kGroups };
    int histogram[kGroups][10] = {{0}};
    std::size_t total[kGroups] = {0}, same[kGroups] = {0}, localized[kGroups] = {0};
    for (const auto& net : nets) {
      const auto r = sim::response_classes<2>(net);
      const auto b = sim::buckler_classes<2>(net);
      const double weak = 0.1 * net.force.mean();
      for (std::size_t c = 0; c < net.contacts(); ++c) {
        const double t =
            std::log(r.participation[c] * double(net.particles)) / std::log(double(net.particles));
        const bool is_buckler = b[c] == Class::kLocalized;
        for (int g :
             {int(kAll),
              net.force[c] < weak ? (is_buckler ? int(kWeakBuckler) : int(kWeakOther)) : -1}) {
          if (g < 0) continue;
          ++histogram[g][std::clamp(int(t * 10), 0, 9)];
          ++total[g];
          same[g] += r.classes[c] == b[c];
          localized[g] += r.classes[c] == Class::kLocalized;
        }
      }
    }
    const char* names[kGroups] = {"weak, buckler", "weak, other", "all"};
    for (int g = 0; g < kGroups; ++g) {
      std::ostringstream h;
      for (int k : histogram[g]) h << k << " ";
      BOOST_TEST_MESSAGE("N = " << n << " (" << nets.size() << " isostatic packings), " << names[g]
                                << ": " << total[g] << " contacts, " << localized[g]
                                << " response-localized, agreement with the buckler rule "
                                << double(same[g]) / double(total[g]) << "; t histogram "
                                << h.str());
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
