#pragma once
// Named columns of one or more TSV files, concatenated row-wise, with each row's file:line so
// that errors the library reports by element index can name the file and line.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "jamscale/analysis/error.hpp"

namespace jamscale::analyze {

class ColumnSet {
 public:
  /// Reads `columns` (empty names are skipped) from every file; a file lacking one is an error
  /// naming the file and the available columns. Throws UsageError.
  ColumnSet(const std::vector<std::string>& files, const std::vector<std::string>& columns);

  /// The concatenated values of a column given to the constructor (empty span for "").
  std::span<const double> column(const std::string& name) const;
  std::size_t rows() const { return where_.size(); }
  /// "file:line" of concatenated row `row`.
  std::string location(std::size_t row) const;

  /// A library error as a UsageError: prefixed with file:line when it is about one element
  /// (an index into these rows), and with `context` (e.g. "fit") otherwise.
  [[noreturn]] void rethrow(const analysis::AnalysisError& e, const std::string& context) const;

 private:
  std::vector<std::string> files_, names_;
  std::vector<std::vector<double>> values_;
  std::vector<std::pair<std::size_t, std::size_t>> where_;  // (file index, line)
};

}  // namespace jamscale::analyze
