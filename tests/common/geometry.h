// Pose comparisons shared by the plugin tests.
#ifndef STEREOBENCH_TESTS_COMMON_GEOMETRY_H_
#define STEREOBENCH_TESTS_COMMON_GEOMETRY_H_

#include <Eigen/Geometry>

#include <cmath>

namespace stereobench {
namespace test {

// The angle of the rotation between a and b, in degrees.
inline double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / M_PI;
}

}  // namespace test
}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_COMMON_GEOMETRY_H_
