#include "jamscale/analysis/tsv_table.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <istream>
#include <string>

#include "cli_support.hpp"
#include "jamscale/analysis/error.hpp"

namespace jamscale::analysis {
namespace {

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (true) {
    i = line.find_first_not_of(" \t", i);
    if (i == std::string_view::npos) break;
    const std::size_t end = std::min(line.find_first_of(" \t", i), line.size());
    fields.push_back(line.substr(i, end - i));
    i = end;
  }
  return fields;
}

bool is_skipped(std::string_view line) {
  const std::size_t i = line.find_first_not_of(" \t");
  return i == std::string_view::npos || line[i] == '#';
}

// A whole field as a C number; a leading '+' is accepted (std::from_chars refuses it).
bool parse_number(std::string_view field, double& value) {
  if (field.size() > 1 && field[0] == '+' && field[1] != '-') field.remove_prefix(1);
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  return ec == std::errc() && end == field.data() + field.size();
}

std::string ordinal_column(std::size_t i, const std::string& name) {
  return "column " + std::to_string(i + 1) + " ('" + name + "')";
}

}  // namespace

TsvTable TsvTable::read(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw AnalysisError(file.string() + ": cannot open the file for reading");
  return parse(in, file.string());
}

TsvTable TsvTable::parse(std::istream& in, std::string source) {
  TsvTable t;
  t.source_ = std::move(source);
  std::string line;
  bool have_header = false;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (is_skipped(line)) continue;
    const auto fields = split_fields(line);
    const std::string where = t.source_ + ":" + std::to_string(number);
    if (!have_header) {
      double ignored = 0;
      if (std::all_of(fields.begin(), fields.end(),
                      [&](std::string_view f) { return parse_number(f, ignored); })) {
        throw AnalysisError(where +
                            ": expected the header of column names, found a row of "
                            "numbers (the first line that is not a '#' comment names the columns)");
      }
      for (const auto f : fields) {
        if (std::find(t.names_.begin(), t.names_.end(), f) != t.names_.end()) {
          throw AnalysisError(where + ": column name '" + std::string(f) + "' appears twice");
        }
        t.names_.emplace_back(f);
      }
      t.values_.resize(t.names_.size());
      have_header = true;
      continue;
    }
    if (fields.size() != t.names_.size()) {
      throw AnalysisError(where + ": " + std::to_string(fields.size()) +
                          " fields, the header has " + std::to_string(t.names_.size()) +
                          " columns");
    }
    for (std::size_t c = 0; c < fields.size(); ++c) {
      double v = 0;
      if (!parse_number(fields[c], v)) {
        throw AnalysisError(where + ": " + ordinal_column(c, t.names_[c]) + ": '" +
                            std::string(fields[c]) + "' is not a number");
      }
      t.values_[c].push_back(v);
    }
    t.lines_.push_back(number);
  }
  if (in.bad()) throw AnalysisError(t.source_ + ": read error");
  if (!have_header) {
    throw AnalysisError(t.source_ + ": no header line (the file is empty or only has comments)");
  }
  return t;
}

bool TsvTable::has_column(std::string_view name) const {
  return std::find(names_.begin(), names_.end(), name) != names_.end();
}

std::span<const double> TsvTable::column(std::string_view name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it != names_.end()) return values_[static_cast<std::size_t>(it - names_.begin())];
  std::string msg = source_ + ": no column '" + std::string(name) + "'";
  const std::string near = cli::closest_match(name, names_);
  if (!near.empty()) msg += " (did you mean '" + near + "'?)";
  msg += "; available:";
  for (const auto& n : names_) msg += " " + n;
  throw AnalysisError(msg);
}

std::string TsvTable::location(std::size_t row) const {
  return source_ + ":" + std::to_string(line_of_row(row));
}

}  // namespace jamscale::analysis
