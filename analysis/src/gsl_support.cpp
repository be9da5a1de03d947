#include "gsl_support.hpp"

#include <gsl/gsl_errno.h>

#include <string>

#include "jamscale/analysis/error.hpp"

namespace jamscale::analysis::detail {

void use_gsl_without_abort() {
  static const bool once = [] {
    gsl_set_error_handler_off();
    return true;
  }();
  (void)once;
}

void check_gsl(int status, std::string_view what) {
  if (status == GSL_SUCCESS) return;
  throw AnalysisError(std::string(what) + ": GSL error " + std::to_string(status) + " (" +
                      gsl_strerror(status) + ")");
}

void throw_allocation_failure(std::string_view what) {
  throw AnalysisError(std::string(what) + ": GSL could not allocate memory");
}

}  // namespace jamscale::analysis::detail
