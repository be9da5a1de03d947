#include "jamscale/theory/theta.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <sstream>
#include <system_error>

#include "number_format.hpp"

namespace jamscale::theory {
namespace {

constexpr std::array<NamedThetaE, 2> kNamed{{
    {"numerics", kThetaENumerics,
     "packings in 2D and 3D (Lerner, During, Wyart 2013; DeGiuli et al. 2014), paper Sec. I"},
    {"replica", kThetaEReplica,
     "infinite-dimension replica theory (Charbonneau et al. 2014-15) via DeGiuli et al. 2014"},
}};

}  // namespace

std::span<const NamedThetaE> named_theta_e_values() { return kNamed; }

double validate_theta_e(double theta_e) {
  if (!std::isfinite(theta_e)) {
    throw TheoryError("theta_e = " + format_number(theta_e) +
                      " is not finite; accepted: finite theta_e > -1");
  }
  if (theta_e <= -1.0) {
    throw TheoryError("theta_e = " + format_number(theta_e) +
                      " is <= -1: the weak-force density P(f) ~ f^theta_e cannot be integrated "
                      "from f = 0 (Eq. (16) has its pole at theta_e = -1); accepted: theta_e > -1");
  }
  return theta_e;
}

double parse_theta_e(std::string_view text) {
  for (const auto& named : kNamed) {
    if (text == named.name) return named.value;
  }
  double value = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || ptr != last || text.empty()) {
    std::ostringstream msg;
    msg << "theta_e '" << text << "' is neither a number nor a named value (";
    for (std::size_t i = 0; i < kNamed.size(); ++i) {
      msg << (i ? ", " : "") << kNamed[i].name << " = " << format_number(kNamed[i].value);
    }
    msg << "); accepted: finite theta_e > -1";
    throw TheoryError(msg.str());
  }
  return validate_theta_e(value);
}

double validate_theta_ell(double theta_ell) {
  if (!std::isfinite(theta_ell) || theta_ell <= -1.0 || theta_ell >= 1.0) {
    throw TheoryError("theta_ell = " + format_number(theta_ell) +
                      " is outside (-1, 1): P(f) ~ f^theta_ell is not integrable at f = 0 for "
                      "theta_ell <= -1, and theta_e = 2 theta_ell/(1 - theta_ell) has its pole at 1");
  }
  return theta_ell;
}

double theta_e_from_theta_ell(double theta_ell) {
  validate_theta_ell(theta_ell);
  return 2.0 * theta_ell / (1.0 - theta_ell);
}

double theta_ell_from_theta_e(double theta_e) {
  validate_theta_e(theta_e);
  return theta_e / (2.0 + theta_e);
}

}  // namespace jamscale::theory
