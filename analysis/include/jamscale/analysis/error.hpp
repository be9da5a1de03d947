#pragma once
/// \file error.hpp
/// The one error type of the analysis library. The library never prints and never exits: every
/// problem with its input is an AnalysisError whose message names the input (file, column or
/// array), the offending value and the accepted range.

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>

namespace jamscale::analysis {

/// Invalid input or a failed numerical step. `element()` is the index of the offending element in
/// the caller's array when the error is about one element, so that a main can translate it to a
/// file and line (the library sees arrays, not files).
class AnalysisError : public std::runtime_error {
 public:
  explicit AnalysisError(const std::string& what, std::optional<std::size_t> element = {})
      : std::runtime_error(what), element_(element) {}
  std::optional<std::size_t> element() const { return element_; }

 private:
  std::optional<std::size_t> element_;
};

}  // namespace jamscale::analysis
