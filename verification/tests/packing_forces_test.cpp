// The small-force exponents of a packing ensemble (packing_forces.hpp): forces.tsv as the sim
// writes it is parsed (and a malformed one refused, naming file and line); θe and θ_ℓ are
// recovered per class and rule from seeded synthetic packings with known small-force laws; a
// packing where the response rule did not apply is left out of that rule only; too few packings
// give no number and a reason.
#include "jamscale/verification/packing_forces.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "jamscale/verification/claims.hpp"

namespace fs = std::filesystem;
namespace jv = jamscale::verification;

namespace {

// u in (0, 1] from the 53 top bits of mt19937_64 (whose output sequence the standard fixes).
double uniform(std::mt19937_64& g) { return (double(g() >> 11) + 1.0) * 0x1.0p-53; }

// A Weibull force of shape 1 + θ: P(w) ∼ w^θ at small w.
double weibull(std::mt19937_64& g, double theta) { return std::pow(-std::log(uniform(g)), 1.0 / (1.0 + theta)); }

// One packing of `extended` + `localized` contacts, f/⟨f⟩ over all of them, both rules agreeing
// (response '-' when `no_response`).
jv::PackingForces packing(std::mt19937_64& g, std::size_t extended, std::size_t localized, bool no_response) {
  jv::PackingForces p;
  for (std::size_t c = 0; c < extended + localized; ++c) {
    const bool ext = c < extended;
    p.force_over_mean.push_back(weibull(g, ext ? 0.44 : 0.17));
    p.buckler.push_back(ext ? 'e' : 'l');
    p.response.push_back(no_response ? '-' : ext ? 'e' : 'l');
  }
  double mean = 0;
  for (double f : p.force_over_mean) mean += f;
  mean /= double(p.force_over_mean.size());
  for (double& f : p.force_over_mean) f /= mean;
  return p;
}

fs::path temp_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "jamscale_packing_forces_test";
  fs::create_directories(dir);
  const fs::path f = dir / name;
  std::ofstream(f) << text;
  return f;
}

// The stochastic rule: the true θ within 3σ (σ = bootstrap ⊕ window), seeds fixed.
constexpr double kSigmas = 3.0;

}  // namespace

BOOST_AUTO_TEST_CASE(reads_the_file_the_packing_runner_writes) {
  const fs::path f = temp_file("forces.tsv",
                               "# comment line\n"
                               "i\tj\tforce\tforce_over_mean\tbuckler\tresponse\tn_eff\n"
                               "0\t3\t1e-6\t0.5\textended\tlocalized\t2.5\n"
                               "1\t4\t3e-6\t1.5\tlocalized\t-\tnan\n");
  const jv::PackingForces p = jv::read_packing_forces(f);
  BOOST_TEST_REQUIRE(p.force_over_mean.size() == 2u);
  BOOST_TEST(p.force_over_mean[0] == 0.5);
  BOOST_TEST(p.force_over_mean[1] == 1.5);
  BOOST_TEST(std::string(p.buckler.begin(), p.buckler.end()) == "el");
  BOOST_TEST(std::string(p.response.begin(), p.response.end()) == "l-");
}

BOOST_AUTO_TEST_CASE(a_malformed_file_is_refused_with_its_name_and_line) {
  const auto message = [](const fs::path& f) {
    try {
      jv::read_packing_forces(f);
    } catch (const jv::VerificationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const fs::path bad_class = temp_file("bad_class.tsv",
                                       "i\tj\tforce\tforce_over_mean\tbuckler\tresponse\tn_eff\n"
                                       "0\t3\t1e-6\t0.5\tmedium\tlocalized\t2.5\n");
  BOOST_TEST(message(bad_class).find("bad_class.tsv: line 2") != std::string::npos, message(bad_class));
  const fs::path no_column = temp_file("no_column.tsv", "i\tj\tforce\n0\t1\t2\n");
  BOOST_TEST(message(no_column).find("no column 'force_over_mean'") != std::string::npos, message(no_column));
  const fs::path short_row = temp_file("short_row.tsv",
                                       "i\tj\tforce\tforce_over_mean\tbuckler\tresponse\tn_eff\n0\t3\t1e-6\n");
  BOOST_TEST(message(short_row).find("line 2 has 3 fields") != std::string::npos, message(short_row));
}

BOOST_AUTO_TEST_CASE(theta_e_and_theta_ell_are_recovered_per_class_and_rule) {
  std::mt19937_64 g(7);
  std::vector<jv::PackingForces> packings;
  // 24 packings of 500 extended and 300 localized contacts; the last one without the response
  // rule (as a packing whose backbone is not isostatic).
  for (int k = 0; k < 24; ++k) packings.push_back(packing(g, 500, 300, k == 23));
  const nlohmann::json o = jv::force_exponent_observables(packings);
  for (const auto& [name, theta] : {std::pair{"theta_e_buckler", 0.44}, std::pair{"theta_ell_buckler", 0.17},
                                    std::pair{"theta_e_response", 0.44}, std::pair{"theta_ell_response", 0.17}}) {
    BOOST_TEST_REQUIRE(o.contains(name));
    const auto& x = o[name];
    BOOST_TEST_REQUIRE(x["mean"].is_number(), name << ": " << x.dump());
    const double m = x["mean"].get<double>(), s = x["error"].get<double>();
    BOOST_TEST_MESSAGE(name << " = " << m << " ± " << s);
    BOOST_TEST(std::abs(m - theta) <= kSigmas * s, name << " = " << m << " ± " << s << ", true " << theta);
    // Resolution: 0.44 and 0.17 (the two classes' exponents) must be told apart.
    BOOST_TEST(s < 0.1, name << ": sigma " << s);
    BOOST_TEST(x["error_converged"].get<bool>());
  }
  BOOST_TEST(o["theta_e_buckler"]["samples"].get<std::size_t>() == 24u);
  BOOST_TEST(o["theta_e_response"]["samples"].get<std::size_t>() == 23u);
}

BOOST_AUTO_TEST_CASE(too_few_packings_give_no_number_and_a_reason) {
  std::mt19937_64 g(3);
  std::vector<jv::PackingForces> packings;
  for (int k = 0; k < 3; ++k) packings.push_back(packing(g, 500, 300, false));
  const nlohmann::json o = jv::force_exponent_observables(packings);
  BOOST_TEST(o["theta_e_buckler"]["mean"].is_null());
  BOOST_TEST(!o["theta_e_buckler"]["error_converged"].get<bool>());
  BOOST_TEST(o["theta_e_buckler"]["reason"].get<std::string>().find("no small-force fit") != std::string::npos);
}
