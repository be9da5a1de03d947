// The gnuplot-style TSV reader: comments, header, tabs and spaces; errors with file:line.
#include "jamscale/analysis/tsv_table.hpp"

#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "jamscale/analysis/error.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;

namespace {

an::TsvTable parse(const std::string& text) {
  std::istringstream in(text);
  return an::TsvTable::parse(in, "run.tsv");
}

using jamscale::analysis::testing::message_of;

}  // namespace

BOOST_AUTO_TEST_SUITE(tsv_table)

BOOST_AUTO_TEST_CASE(reads_comments_header_tabs_and_spaces) {
  const auto t = parse(
      "# jamscale-sim timeseries\n"
      "   # indented comment\n"
      "strain\tpressure  mu\n"
      "0.01\t1.5\t0.1\n"
      "\n"                         // gnuplot block separator
      "0.02   1.25e0 \t +0.2\r\n"  // spaces, mixed runs, a '+', CRLF
      "# trailing comment\n"
      "0.03\tnan\t-inf\n");
  BOOST_TEST(t.columns() == (std::vector<std::string>{"strain", "pressure", "mu"}),
             boost::test_tools::per_element());
  BOOST_REQUIRE(t.rows() == 3u);
  BOOST_TEST(t.column("pressure")[1] == 1.25);
  BOOST_TEST(t.column("mu")[1] == 0.2);
  BOOST_TEST(std::isnan(t.column("pressure")[2]));  // gnuplot's missing value
  BOOST_TEST(std::isinf(t.column("mu")[2]));
  BOOST_TEST(t.line_of_row(0) == 4u);
  BOOST_TEST(t.location(2) == "run.tsv:8");
  BOOST_TEST(t.has_column("strain"));
  BOOST_TEST(!t.has_column("Strain"));
}

BOOST_AUTO_TEST_CASE(reads_a_file_from_disk) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("jamscale_tsv_test_" + std::to_string(::getpid()) + ".tsv");
  std::ofstream(path) << "x\ty\n1\t2\n3\t4\n";
  const auto t = an::TsvTable::read(path);
  std::filesystem::remove(path);
  BOOST_TEST(t.source() == path.string());
  BOOST_TEST(t.column("y")[1] == 4.0);
  BOOST_TEST(message_of([&] { an::TsvTable::read(path); }).find("cannot open") !=
             std::string::npos);
}

BOOST_AUTO_TEST_CASE(rejects_ragged_rows_with_file_and_line) {
  const auto m = message_of([] { parse("# c\na b c\n1 2 3\n4 5\n"); });
  BOOST_TEST(m == "run.tsv:4: 2 fields, the header has 3 columns", m);
}

BOOST_AUTO_TEST_CASE(rejects_non_numeric_cells_naming_line_and_column) {
  const auto m = message_of([] { parse("a\tb\n1\t2\n3\tfoo\n"); });
  BOOST_TEST(m == "run.tsv:3: column 2 ('b'): 'foo' is not a number", m);
  BOOST_TEST(message_of([] { parse("a\n1.5x\n"); }).find("'1.5x' is not a number") !=
             std::string::npos);
}

BOOST_AUTO_TEST_CASE(rejects_unknown_columns_listing_the_available_ones) {
  const auto t = parse("strain pressure mu\n1 2 3\n");
  const auto m = message_of([&] { t.column("presure"); });
  BOOST_TEST(m == "run.tsv: no column 'presure' (did you mean 'pressure'?); available: strain "
                  "pressure mu",
             m);
  BOOST_TEST(message_of([&] { t.column("zzzzzzzz"); }).find("did you mean") == std::string::npos);
}

BOOST_AUTO_TEST_CASE(rejects_missing_or_numeric_header_and_duplicate_names) {
  BOOST_TEST(message_of([] { parse("# only comments\n\n"); }).find("run.tsv: no header line") ==
             0u);
  BOOST_TEST(message_of([] { parse("1 2\n3 4\n"); }).find("run.tsv:1: expected the header") == 0u);
  BOOST_TEST(
      message_of([] { parse("a b a\n"); }).find("run.tsv:1: column name 'a' appears twice") == 0u);
}

BOOST_AUTO_TEST_CASE(header_only_file_has_zero_rows) {
  const auto t = parse("a b\n");
  BOOST_TEST(t.rows() == 0u);
  BOOST_TEST(t.column("a").empty());
}

BOOST_AUTO_TEST_SUITE_END()
