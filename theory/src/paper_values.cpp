#include "jamscale/theory/paper_values.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <mutex>
#include <string>

#include "jamscale/theory/exponents.hpp"
#include "jamscale/theory/theta.hpp"
#include "number_format.hpp"

namespace jamscale::theory {
namespace detail {
// Generated at configure time from paper-checks/*.tsv (theory/CMakeLists.txt).
extern const std::string_view kPaperNumbersTsv;
extern const std::string_view kTable1Tsv;
extern const std::string_view kLiteratureTsv;
}  // namespace detail

namespace {

// Round-off allowance for numbers the paper states exactly ("3", "1/2"): the theory's values are
// short chains of double operations on small integers.
constexpr double kExactTolerance = 1e-12;

std::vector<std::string> split(std::string_view s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t pos = s.find(sep, start);
    out.emplace_back(s.substr(start, pos == std::string_view::npos ? pos : pos - start));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return out;
}

bool parse_double(std::string_view s, double& out) {
  if (s.empty()) return false;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size() && std::isfinite(out);
}

// Parses "0.35", "-2", "1/2".
bool parse_printed(std::string_view s, double& out) {
  const auto slash = s.find('/');
  if (slash == std::string_view::npos) return parse_double(s, out);
  double p = 0.0, q = 0.0;
  if (!parse_double(s.substr(0, slash), p) || !parse_double(s.substr(slash + 1), q) || q == 0.0) {
    return false;
  }
  out = p / q;
  return true;
}

// A TSV table: '#' comment lines, one header row, then rows of exactly the header's width.
class Table {
 public:
  Table(std::string_view file, std::string_view text, std::vector<std::string> columns)
      : file_(file) {
    std::size_t line_no = 0;
    bool header_seen = false;
    for (const std::string& raw : split(text, '\n')) {
      ++line_no;
      std::string_view line = raw;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (line.empty() || line.front() == '#') continue;
      if (line.find(';') != std::string_view::npos) {
        fail(line_no, "contains ';', which CMake cannot read in test names (use ' - ')");
      }
      auto fields = split(line, '\t');
      if (!header_seen) {
        if (fields != columns) fail(line_no, "header must be the columns " + join(columns));
        header_seen = true;
        continue;
      }
      if (fields.size() != columns.size()) {
        fail(line_no, "expected " + std::to_string(columns.size()) +
                          " tab-separated fields, found " + std::to_string(fields.size()));
      }
      rows_.push_back({line_no, std::move(fields)});
    }
    if (!header_seen) fail(line_no, "no header row");
  }

  struct Row {
    std::size_t line;
    std::vector<std::string> fields;
  };
  const std::vector<Row>& rows() const { return rows_; }

  [[noreturn]] void fail(std::size_t line, const std::string& what) const {
    throw TheoryError("paper-checks/" + std::string(file_) + ":" + std::to_string(line) + ": " +
                      what);
  }

 private:
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  }
  std::string_view file_;
  std::vector<Row> rows_;
};

bool known_quantity(std::string_view key) {
  if (key.starts_with("theta_e.")) {
    const auto name = key.substr(8);
    const auto named = named_theta_e_values();
    return std::any_of(named.begin(), named.end(), [&](const auto& n) { return n.name == name; });
  }
  return find_exponent(key) != nullptr;
}

int parse_sign(const Table& t, const Table::Row& r, const std::string& s) {
  if (s == "1") return 1;
  if (s == "-1") return -1;
  t.fail(r.line, "sign '" + s + "' must be 1 or -1");
}

struct PaperData {
  std::vector<PaperNumber> numbers;
  std::vector<Table1Row> table1;
  std::vector<LiteratureValue> literature;
};

const PaperData& data() {
  static const PaperData d = [] {
    PaperData p;
    parse_paper_data(detail::kPaperNumbersTsv, detail::kTable1Tsv, detail::kLiteratureTsv,
                     p.numbers, p.table1, p.literature);
    return p;
  }();
  return d;
}

}  // namespace

double PaperNumber::value() const {
  double v = 0.0;
  if (!parse_printed(printed, v)) {
    throw TheoryError("paper number " + id + ": printed value '" + printed + "' is not a number");
  }
  return sign * v;
}

double PaperNumber::tolerance() const {
  const auto dot = printed.find('.');
  if (dot == std::string::npos) return kExactTolerance;
  const auto decimals = static_cast<int>(printed.size() - dot - 1);
  return 0.5 * std::pow(10.0, -decimals);
}

void parse_paper_data(std::string_view numbers_tsv, std::string_view table1_tsv,
                      std::string_view literature_tsv, std::vector<PaperNumber>& numbers,
                      std::vector<Table1Row>& table1, std::vector<LiteratureValue>& literature) {
  numbers.clear();
  table1.clear();
  literature.clear();

  const Table tn("paper_numbers.tsv", numbers_tsv,
                 {"id", "key", "printed", "sign", "provenance", "agrees_at", "note"});
  for (const auto& r : tn.rows()) {
    const auto& f = r.fields;
    PaperNumber n;
    n.id = f[0];
    n.key = f[1];
    n.printed = f[2];
    n.sign = parse_sign(tn, r, f[3]);
    n.provenance = f[4];
    if (!f[5].empty()) n.agrees_at = split(f[5], ',');
    n.note = f[6];
    if (!known_quantity(n.key)) tn.fail(r.line, "unknown key '" + n.key + "'");
    double v = 0.0;
    if (!parse_printed(n.printed, v)) tn.fail(r.line, "printed '" + n.printed + "' is no number");
    for (const auto& name : n.agrees_at) {
      if (!known_quantity("theta_e." + name)) {
        tn.fail(r.line, "agrees_at names '" + name + "', not a named theta_e");
      }
    }
    if (std::any_of(numbers.begin(), numbers.end(), [&](const auto& o) { return o.id == n.id; })) {
      tn.fail(r.line, "duplicate id '" + n.id + "'");
    }
    numbers.push_back(std::move(n));
  }

  const Table tt("table1.tsv", table1_tsv, {"id", "regime", "relation", "prediction", "numbers"});
  for (const auto& r : tt.rows()) {
    const auto& f = r.fields;
    Table1Row row{f[0], f[1], f[2], f[3], split(f[4], ',')};
    for (const auto& id : row.numbers) {
      if (std::none_of(numbers.begin(), numbers.end(), [&](const auto& n) { return n.id == id; })) {
        tt.fail(r.line, "numbers names '" + id + "', not an id of paper_numbers.tsv");
      }
    }
    table1.push_back(std::move(row));
  }

  const Table tl("literature.tsv", literature_tsv,
                 {"row", "column", "key", "sign", "value", "error", "source", "note"});
  for (const auto& r : tl.rows()) {
    const auto& f = r.fields;
    LiteratureValue l;
    l.row = f[0];
    l.column = f[1];
    l.key = f[2];
    l.sign = parse_sign(tl, r, f[3]);
    if (!parse_double(f[4], l.value)) tl.fail(r.line, "value '" + f[4] + "' is no number");
    if (!f[5].empty()) {
      double e = 0.0;
      if (!parse_double(f[5], e) || e < 0.0) tl.fail(r.line, "error '" + f[5] + "' is no error");
      l.error = e;
    }
    l.source = f[6];
    l.note = f[7];
    if (l.column != "experiment" && l.column != "frictionless" && l.column != "frictional") {
      tl.fail(r.line, "column '" + l.column + "' must be experiment, frictionless or frictional");
    }
    if (!find_exponent(l.key)) tl.fail(r.line, "unknown key '" + l.key + "'");
    literature.push_back(std::move(l));
  }
}

const std::vector<PaperNumber>& paper_numbers() { return data().numbers; }
const std::vector<Table1Row>& table1_rows() { return data().table1; }
const std::vector<LiteratureValue>& literature_values() { return data().literature; }

const PaperNumber* find_paper_number(std::string_view id) {
  const auto& all = paper_numbers();
  auto it = std::find_if(all.begin(), all.end(), [&](const auto& n) { return n.id == id; });
  return it == all.end() ? nullptr : &*it;
}

double paper_quantity(std::string_view key, double theta_e) {
  if (key.starts_with("theta_e.")) {
    for (const auto& n : named_theta_e_values()) {
      if (key.substr(8) == n.name) return n.value;
    }
  } else if (const ExponentInfo* e = find_exponent(key)) {
    return e->value(theta_e);
  }
  throw TheoryError("unknown paper quantity '" + std::string(key) + "'");
}

std::vector<PaperCheck> check_paper_number(const PaperNumber& entry) {
  std::vector<PaperCheck> out;
  const double printed = entry.value();
  const double tol = entry.tolerance();
  for (const auto& named : named_theta_e_values()) {
    const double theory = paper_quantity(entry.key, named.value);
    out.push_back({std::string(named.name), named.value, theory, printed, tol,
                   std::abs(theory - printed) <= tol});
  }
  return out;
}

}  // namespace jamscale::theory
