// Every file of tests/corpus/<target>/ (inputs that once crashed or hung a reader under the fuzzer,
// and seeds) through the same entry point as the fuzz target (entry_points.hpp), in the normal
// build: each must be accepted or refused with the reader's own error. So CI guards the fuzz
// findings without clang; the fuzzing itself is scripts/fuzz, not a ctest.
#include <boost/test/unit_test.hpp>
#include <filesystem>

#include "entry_points.hpp"
#include "jamscale/test_support.hpp"

namespace fs = std::filesystem;
using jamscale::testing::slurp;

BOOST_AUTO_TEST_CASE(every_corpus_file_is_accepted_or_refused_with_the_readers_error) {
  const fs::path root = JAMSCALE_CORPUS_DIR;
  BOOST_REQUIRE(fs::is_directory(root));
  std::size_t files = 0;
  for (const auto& target : jamscale::fuzz::targets()) {
    const fs::path dir = root / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& f : fs::directory_iterator(dir)) {
      if (!f.is_regular_file() || f.path().filename() == "README.md") continue;
      ++files;
      const std::string bytes = slurp(f.path());
      try {
        (void)jamscale::fuzz::entry_point(target)(bytes);
      } catch (const std::exception& e) {
        BOOST_ERROR(f.path().string() << ": not the reader's own error: " << e.what());
      }
    }
  }
  // The corpus holds the findings of scripts/fuzz (tests/corpus/README.md): an empty one means
  // the directory moved.
  BOOST_TEST(files > 0u);
}

BOOST_AUTO_TEST_CASE(the_checkpoint_entry_point_refuses_foreign_and_truncated_bytes) {
  using jamscale::fuzz::Outcome;
  BOOST_TEST((jamscale::fuzz::checkpoint("") == Outcome::kRefused));
  BOOST_TEST((jamscale::fuzz::checkpoint(std::string(64, 'x')) == Outcome::kRefused));
  BOOST_TEST(
      (jamscale::fuzz::scene("name = \"x\"\n[system]\nparticles = -1\n") == Outcome::kRefused));
  BOOST_TEST((jamscale::fuzz::tsv("a\tb\n1\t2\n") == Outcome::kAccepted));
  BOOST_TEST((jamscale::fuzz::tsv("a\tb\n1\tzz\n") == Outcome::kRefused));
}
