// paper_check ID: checks one number the paper prints against the theory module, at every named
// θe, and asserts that it agrees at exactly the θe values recorded in paper_numbers.tsv
// (agrees_at). A recorded discrepancy (agrees_at empty) is thus asserted, not hidden: if a formula
// changed so that the printed number suddenly matched, or stopped matching, this fails.
// Exit 0: as recorded. Exit 1: not as recorded. Exit 2: unknown id.

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "jamscale/theory/paper_values.hpp"

namespace th = jamscale::theory;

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
