// paper_check ID: checks one number the paper prints against the theory module, at every named
// θe, and asserts that it agrees at exactly the θe values recorded in paper_numbers.tsv
// (agrees_at). A recorded discrepancy (agrees_at empty) is thus asserted, not hidden: if a formula
// changed so that the printed number suddenly matched, or stopped matching, this fails.
//
// Rows whose key is a named θe ("theta_e.numerics", "theta_e.replica") are the theory's inputs, not
// its predictions: their value does not depend on the θe the other rows are evaluated at, so
// "agrees at every named θe" would compare a constant with itself. For them this checks the input
// instead (check_input below) and ignores agrees_at; the ctest is labelled theory_input, not paper.
// Exit 0: as recorded. Exit 1: not as recorded. Exit 2: unknown id.

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "jamscale/theory/paper_values.hpp"
#include "jamscale/theory/theta.hpp"

namespace th = jamscale::theory;

namespace {

// Round-off of θe → θ_ℓ → θe through two short chains of double operations on numbers of order 1.
constexpr double kRoundTripTolerance = 1e-12;

// The paper's footnote to Eq. (08), the marginal-stability relation θe = 2θ_ℓ/(1 − θ_ℓ), written
// out here from the paper rather than taken from the library, so that it checks the library's
// theta_ell_from_theta_e.
double footnote_theta_e(double theta_ell) {
  return 2.0 * theta_ell / (1.0 - theta_ell);
}

// A named θe row (key "theta_e.NAME"): the value the code uses under NAME is the printed one.
//  1. the named constant (theta.hpp) gives the printed number to half a unit of its last digit;
//  2. NAME resolves to that constant where users give it (parse_theta_e: --theta-e and scenes);
//  3. the library's θ_ℓ at that θe is a force exponent in (0, 1), and the footnote's relation
//     takes it back to the constant, to round-off.
// Returns the number of failed parts (each printed).
int check_input(const th::PaperNumber& n) {
  const std::string name = n.key.substr(std::string("theta_e.").size());
  const double value = th::paper_quantity(n.key, 0.0);  // a named θe: independent of the argument
  int failed = 0;
  auto part = [&](bool ok, const char* what, double got, double want, double tol) {
    std::printf("  %-52s %.10g vs %.10g (tolerance %.3g) -> %s\n", what, got, want, tol,
                ok ? "ok" : "FAIL");
    failed += ok ? 0 : 1;
  };
  part(std::abs(value - n.value()) <= n.tolerance(), "named constant against the printed value",
       value, n.value(), n.tolerance());
  const double parsed = th::parse_theta_e(name);
  part(parsed == value, "parse_theta_e(name) against the named constant", parsed, value, 0.0);
  const double theta_ell = th::theta_ell_from_theta_e(value);
  part(theta_ell > 0.0 && theta_ell < 1.0, "theta_ell(theta_e) inside (0, 1)", theta_ell, 0.5, 0.5);
  const double back = footnote_theta_e(theta_ell);
  part(std::abs(back - value) <= kRoundTripTolerance * value,
       "footnote 2 theta_ell/(1 - theta_ell) against theta_e", back, value,
       kRoundTripTolerance * value);
  return failed;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: paper_check ID   (an id of paper-checks/paper_numbers.tsv)\n");
    return 2;
  }
  try {
    const th::PaperNumber* n = th::find_paper_number(argv[1]);
    if (!n) {
      std::fprintf(stderr, "paper_check: error: no entry '%s' in paper_numbers.tsv\n", argv[1]);
      return 2;
    }
    std::printf("%s: %s printed \"%s\" (sign %+d) -> %.6g, tolerance %.3g (%s)\n", n->id.c_str(),
                n->key.c_str(), n->printed.c_str(), n->sign, n->value(), n->tolerance(),
                n->provenance.c_str());
    if (n->key.starts_with("theta_e.")) {
      std::printf("  an input of the theory, not a prediction: checks the value the code uses\n");
      if (const int failed = check_input(*n); failed > 0) {
        std::printf("FAIL: %d part(s) of the input check\n", failed);
        return 1;
      }
      std::printf("as recorded\n");
      return 0;
    }
    std::vector<std::string> agrees;
    for (const auto& c : th::check_paper_number(*n)) {
      std::printf("  theta_e = %-8.6g (%s): theory %.6f, |theory - printed| = %.3g -> %s\n",
                  c.theta_e, c.theta_name.c_str(), c.theory, std::abs(c.theory - c.printed),
                  c.agrees ? "agrees" : "differs");
      if (c.agrees) agrees.push_back(c.theta_name);
    }
    if (!n->note.empty()) std::printf("  note: %s\n", n->note.c_str());
    if (agrees != n->agrees_at) {
      std::string rec, got;
      for (const auto& s : n->agrees_at) rec += s + " ";
      for (const auto& s : agrees) got += s + " ";
      std::printf("FAIL: recorded agrees_at = [ %s], computed = [ %s]\n", rec.c_str(), got.c_str());
      return 1;
    }
    std::printf("%s\n", agrees.empty() ? "as recorded: a discrepancy between the printed number "
                                         "and the formulas"
                                       : "as recorded");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paper_check: error: %s\n", e.what());
    return 2;
  }
}
