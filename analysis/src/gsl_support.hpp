#pragma once
// GSL as the library uses it: the abort-on-error handler switched off once, every status checked.

#include <string_view>

namespace jamscale::analysis::detail {

/// Switches GSL's default (aborting) error handler off; idempotent and thread-safe. Every function
/// that calls GSL calls this first.
void use_gsl_without_abort();

/// Throws AnalysisError "<what>: GSL error <code> (<gsl_strerror>)" unless status is GSL_SUCCESS.
void check_gsl(int status, std::string_view what);

[[noreturn]] void throw_allocation_failure(std::string_view what);

/// A GSL allocation, checked: with the error handler off, GSL returns null when out of memory.
template <class T>
T* check_alloc(T* allocated, std::string_view what) {
  if (allocated == nullptr) throw_allocation_failure(what);
  return allocated;
}

}  // namespace jamscale::analysis::detail
