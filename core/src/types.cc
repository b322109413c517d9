#include "stereobench/types.h"

namespace stereobench {

const char* ToString(FeatureOrigin origin) {
  switch (origin) {
    case FeatureOrigin::kDetected:
      return "detected";
    case FeatureOrigin::kTracked:
      return "tracked";
    case FeatureOrigin::kStereoMatched:
      return "stereo_matched";
    case FeatureOrigin::kBlockMatched:
      return "block_matched";
  }
  return "unknown";
}

Eigen::Isometry3d StereoCalibration::ForwardLookingRobotFromCam(double height_m) {
  Eigen::Isometry3d robot_from_cam = Eigen::Isometry3d::Identity();
  // Columns: camera x (right) = robot -y, camera y (down) = robot -z, camera z (forward) = robot x.
  robot_from_cam.linear() << 0, 0, 1,  //
      -1, 0, 0,                        //
      0, -1, 0;
  robot_from_cam.translation() = Eigen::Vector3d(0, 0, height_m);
  return robot_from_cam;
}

}  // namespace stereobench
