// Disparity prediction: a tracked feature's previous 3D point moved by the motion prior gives the
// disparity the stereo stage should find (SB_FLAG_NEEDS_PRIOR_DEPTH matchers search around it).
#include "pipeline_stages.h"

#include <unordered_map>

namespace stereobench {
namespace internal {

void PredictDisparities(const FeatureSet& prev,
                        const std::optional<Eigen::Isometry3d>& cam_prev_from_cam_cur_prior,
                        const PinholeStereo& rectified, FeatureSet* tracked) {
  std::unordered_map<int64_t, const Feature*> prev_by_id;
  for (const Feature& f : prev.features) prev_by_id[f.id] = &f;
  for (Feature& f : tracked->features) {
    f.has_right = false;
    f.has_point = false;
    f.matched_by = -1;
    f.predicted_disparity_px = 0;
    auto it = prev_by_id.find(f.id);
    if (it == prev_by_id.end() || !it->second->has_point) continue;
    const Eigen::Vector3d p =
        cam_prev_from_cam_cur_prior
            ? Eigen::Vector3d(cam_prev_from_cam_cur_prior->inverse() * it->second->cam_point)
            : it->second->cam_point;
    if (p.z() > 1e-3) {
      f.predicted_disparity_px = static_cast<float>(rectified.fx * rectified.baseline_m / p.z());
    }
  }
}

}  // namespace internal
}  // namespace stereobench
