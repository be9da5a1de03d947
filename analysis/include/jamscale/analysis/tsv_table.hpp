#pragma once
/// \file tsv_table.hpp
/// A numeric table in the gnuplot-style TSV every jamscale tool writes (INTERFACE.md:
/// timeseries.tsv): lines whose first non-blank character is '#' are comments, blank lines are
/// skipped (gnuplot's block separators), the first other line is the header of column names, and
/// every further line is a row of numbers separated by tabs or spaces (any run of them). Numbers
/// are C numbers ("1e-3", "-2", "+0.5", "nan", "inf"; gnuplot writes NaN for missing values). CRLF
/// line ends are accepted.

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace jamscale::analysis {

/// Invariants: column names are unique and non-empty; every column has rows() values; row r came
/// from line line_of_row(r) (1-based) of source().
class TsvTable {
 public:
  /// Reads a file. Throws AnalysisError naming the file (and line and column, for a bad cell).
  static TsvTable read(const std::filesystem::path& file);
  /// Parses a stream; `source` names it in messages (a file name, "<stdin>").
  static TsvTable parse(std::istream& in, std::string source);

  const std::string& source() const { return source_; }
  const std::vector<std::string>& columns() const { return names_; }
  std::size_t rows() const { return lines_.size(); }
  bool has_column(std::string_view name) const;
  /// The values of one column. An unknown name throws AnalysisError listing the available columns,
  /// with "did you mean" for a near miss.
  std::span<const double> column(std::string_view name) const;
  std::size_t line_of_row(std::size_t row) const { return lines_.at(row); }
  /// "source:line" of a row, for messages.
  std::string location(std::size_t row) const;

 private:
  std::string source_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> values_;  // column-major
  std::vector<std::size_t> lines_;
};

}  // namespace jamscale::analysis
