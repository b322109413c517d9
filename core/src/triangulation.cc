// Triangulation of stereo matches in the rectified pinhole model, and the ground truth of the
// triangulated points where the source knows the depth (feature_truth.csv).
#include "pipeline_stages.h"
#include "stereobench/host/runner.h"

#include <cmath>

namespace stereobench {
namespace internal {

int Triangulate(const PinholeStereo& r, FeatureSet* features) {
  int matched = 0;
  for (Feature& f : features->features) {
    if (!f.has_right) continue;
    ++matched;
    if (f.has_point || f.disparity_px <= 0) continue;
    const double z = r.fx * r.baseline_m / f.disparity_px;
    f.cam_point = Eigen::Vector3d((f.left.x - r.cx) * z / r.fx, (f.left.y - r.cy) * z / r.fy, z);
    f.has_point = true;
  }
  return matched;
}

void CollectFeatureTruth(const FeatureSet& features, const cv::Mat& depth, int64_t frame_index,
                         const StereoCalibration& calib, std::vector<FeatureTruth>* out) {
  if (depth.empty() || depth.type() != CV_32FC1) return;
  const PinholeStereo& r = calib.rectified;
  for (const Feature& f : features.features) {
    if (!f.has_point) continue;
    const int u = static_cast<int>(std::lround(f.left.x));
    const int v = static_cast<int>(std::lround(f.left.y));
    if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) continue;
    const double z = depth.at<float>(v, u);
    if (!(z > 0)) continue;
    FeatureTruth t;
    t.frame = frame_index;
    t.id = f.id;
    t.u_px = f.left.x;
    t.v_px = f.left.y;
    t.measured = calib.robot_from_cam * f.cam_point;
    t.truth = calib.robot_from_cam *
              Eigen::Vector3d((f.left.x - r.cx) * z / r.fx, (f.left.y - r.cy) * z / r.fy, z);
    out->push_back(t);
  }
}

}  // namespace internal
}  // namespace stereobench
