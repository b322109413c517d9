// Internal to the core library: the work the host itself does between plugin calls, one
// function per step, each in a file of its name (replenish.cc, disparity_prediction.cc,
// triangulation.cc). The runner (runner.cc) calls them in this order on every frame:
//   tracker -> PredictDisparities -> Replenish -> stereo chain -> Triangulate -> estimator.
#ifndef STEREOBENCH_CORE_SRC_PIPELINE_STAGES_H_
#define STEREOBENCH_CORE_SRC_PIPELINE_STAGES_H_

#include "stereobench/types.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <vector>

namespace stereobench {

struct FeatureTruth;

namespace internal {

// Resets on every tracked feature of `tracked` the fields the host owns (has_right, has_point,
// matched_by: the stereo stage matches every feature again) and sets predicted_disparity_px from
// the same id's 3D point in `prev` moved by `cam_prev_from_cam_cur_prior` (unmoved without a
// prior); 0 where `prev` has no point for the id or the point is behind the camera.
void PredictDisparities(const FeatureSet& prev,
                        const std::optional<Eigen::Isometry3d>& cam_prev_from_cam_cur_prior,
                        const PinholeStereo& rectified, FeatureSet* tracked);

// Adds detections farther than `min_distance_px` from every kept feature until `target` features
// are kept, strongest first (detections arrive strongest first), with new ids from `next_id` and
// the host-owned fields reset (tracked, track_length, has_right, has_point, matched_by, origin
// kDetected); copies their descriptor rows. Returns the number added. min_distance_px <= 0: no
// spacing.
int Replenish(const FeatureSet& detections, int target, float min_distance_px, int64_t* next_id,
              FeatureSet* features);

// Sets cam_point and has_point on every feature with a right correspondence, a positive
// disparity and no point yet (a matcher may triangulate itself), from the rectified pinhole
// model. Returns the number of features with a right correspondence.
int Triangulate(const PinholeStereo& rectified, FeatureSet* features);

// Appends to `out`, for every triangulated feature of `features` whose left pixel has a positive
// ground-truth depth in `depth` (CV_32FC1, nearest pixel), its measured and true position in the
// robot frame.
void CollectFeatureTruth(const FeatureSet& features, const cv::Mat& depth, int64_t frame_index,
                         const StereoCalibration& calib, std::vector<FeatureTruth>* out);

}  // namespace internal
}  // namespace stereobench

#endif  // STEREOBENCH_CORE_SRC_PIPELINE_STAGES_H_
