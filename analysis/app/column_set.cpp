#include "column_set.hpp"

#include <algorithm>

#include "commands.hpp"
#include "jamscale/analysis/tsv_table.hpp"

namespace jamscale::analyze {

ColumnSet::ColumnSet(const std::vector<std::string>& files, const std::vector<std::string>& columns)
    : files_(files) {
  for (const auto& c : columns) {
    if (!c.empty() && std::find(names_.begin(), names_.end(), c) == names_.end()) {
      names_.push_back(c);
    }
  }
  values_.resize(names_.size());
  for (std::size_t f = 0; f < files.size(); ++f) {
    try {
      const auto table = analysis::TsvTable::read(files[f]);
      for (std::size_t c = 0; c < names_.size(); ++c) {
        const auto v = table.column(names_[c]);
        values_[c].insert(values_[c].end(), v.begin(), v.end());
      }
      for (std::size_t r = 0; r < table.rows(); ++r) where_.emplace_back(f, table.line_of_row(r));
    } catch (const analysis::AnalysisError& e) {
      throw UsageError(e.what());
    }
  }
}

std::span<const double> ColumnSet::column(const std::string& name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it == names_.end()) return {};
  return values_[static_cast<std::size_t>(it - names_.begin())];
}

std::string ColumnSet::location(std::size_t row) const {
  return files_[where_[row].first] + ":" + std::to_string(where_[row].second);
}

void ColumnSet::rethrow(const analysis::AnalysisError& e, const std::string& context) const {
  if (e.element() && *e.element() < rows())
    throw UsageError(location(*e.element()) + ": " + e.what());
  throw UsageError(context + ": " + e.what());
}

}  // namespace jamscale::analyze
