// The paper-data format: parsing, its errors, and the tolerance rule.
#include <boost/test/unit_test.hpp>
#include <string>

#include "jamscale/theory/paper_values.hpp"
#include "jamscale/theory/theta.hpp"

namespace th = jamscale::theory;

namespace {
const std::string kNumbersHeader = "id\tkey\tprinted\tsign\tprovenance\tagrees_at\tnote\n";
const std::string kTable1Header = "id\tregime\trelation\tprediction\tnumbers\n";
const std::string kLitHeader = "row\tcolumn\tkey\tsign\tvalue\terror\tsource\tnote\n";

// Parses the three tables; returns the error message, or "" on success.
std::string parse(const std::string& numbers, const std::string& table1 = kTable1Header,
                  const std::string& lit = kLitHeader) {
  std::vector<th::PaperNumber> n;
  std::vector<th::Table1Row> t;
  std::vector<th::LiteratureValue> l;
  try {
    th::parse_paper_data(numbers, table1, lit, n, t, l);
  } catch (const th::TheoryError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

BOOST_AUTO_TEST_SUITE(paper_values)

BOOST_AUTO_TEST_CASE(tolerance_is_half_a_unit_of_the_last_printed_digit) {
  th::PaperNumber n;
  n.printed = "0.35";
  BOOST_TEST(n.tolerance() == 0.005, boost::test_tools::tolerance(1e-12));
  n.printed = "0.423";
  BOOST_TEST(n.tolerance() == 0.0005, boost::test_tools::tolerance(1e-12));
  n.printed = "3";
  BOOST_TEST(n.tolerance() == 1e-12);
  n.printed = "1/2";
  n.sign = -1;
  BOOST_TEST(n.value() == -0.5);
  BOOST_TEST(n.tolerance() == 1e-12);
}

BOOST_AUTO_TEST_CASE(well_formed_tables_parse) {
  const std::string numbers = "# comment\n" + kNumbersHeader +
                              "a.b\tgamma_mu\t0.35\t1\tSec. I\tnumerics,replica\t\n";
  BOOST_TEST(parse(numbers, kTable1Header + "r\tViscous\tx\t0.35\ta.b\n",
                   kLitHeader + "r\tfrictionless\tgamma_mu\t1\t0.37\t0.02\tX\t\n") == "");
}

BOOST_AUTO_TEST_CASE(malformed_tables_are_refused_with_file_and_line) {
  const std::string row = "a.b\tgamma_mu\t0.35\t1\tSec. I\tnumerics\t\n";
  const std::string wrong_width = parse(kNumbersHeader + "a.b\tgamma_mu\t0.35\n");
  BOOST_TEST(wrong_width.find("paper_numbers.tsv:2") != std::string::npos, wrong_width);
  BOOST_TEST(parse("id\tkey\n" + row).find("header") != std::string::npos);
  BOOST_TEST(parse(kNumbersHeader + "a.b\tgamma_mu\t0.35\t1\tSec. I; x\tnumerics\t\n")
                 .find("';'") != std::string::npos);
  BOOST_TEST(parse(kNumbersHeader + "a.b\tgama_mu\t0.35\t1\tSec. I\tnumerics\t\n")
                 .find("unknown key") != std::string::npos);
  BOOST_TEST(parse(kNumbersHeader + "a.b\tgamma_mu\t0.35\t2\tSec. I\tnumerics\t\n")
                 .find("sign") != std::string::npos);
  BOOST_TEST(parse(kNumbersHeader + "a.b\tgamma_mu\tabc\t1\tSec. I\tnumerics\t\n")
                 .find("no number") != std::string::npos);
  BOOST_TEST(parse(kNumbersHeader + "a.b\tgamma_mu\t0.35\t1\tSec. I\tmeasured\t\n")
                 .find("named theta_e") != std::string::npos);
  BOOST_TEST(parse(kNumbersHeader + row + row).find("duplicate") != std::string::npos);
  BOOST_TEST(parse(kNumbersHeader + row, kTable1Header + "r\tV\tx\tp\tno.such\n")
                 .find("table1.tsv:2") != std::string::npos);
  BOOST_TEST(parse(kNumbersHeader + row, kTable1Header,
                   kLitHeader + "r\tsimulation\tgamma_mu\t1\t0.3\t\tX\t\n")
                 .find("column") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(embedded_paper_data_is_complete) {
  BOOST_TEST(th::table1_rows().size() == 11u);  // the paper's Table 1 has 11 rows
  BOOST_TEST(th::paper_numbers().size() >= 30u);
  BOOST_TEST(!th::literature_values().empty());
  for (const auto& row : th::table1_rows()) {
    for (const auto& id : row.numbers) BOOST_TEST(th::find_paper_number(id) != nullptr, id);
  }
}

BOOST_AUTO_TEST_SUITE_END()
