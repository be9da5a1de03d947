// Compiled only to show that the header check (cmake/CheckIncludedHeaders.cmake) finds Eigen
// where it is included: its self-test runs the check on this object and expects a hit.
#include <Eigen/Core>

double jamscale_header_check_canary() {
  return Eigen::Vector2d(3.0, 4.0).norm();
}
