#pragma once
// Internal: numbers in error messages, shortest round-trip form ("0.44", "nan", "-inf").
#include <charconv>
#include <string>

namespace jamscale::theory {

inline std::string format_number(double x) {
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, ptr) : std::string("?");
}

}  // namespace jamscale::theory
