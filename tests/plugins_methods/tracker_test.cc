// The descriptor tracker on a known image translation, with and without an odometry prior.
#include "methods_test_util.h"

#include <gtest/gtest.h>
#include <opencv2/core/hal/hal.hpp>

#include <cmath>
#include <optional>
#include <set>

namespace stereobench {
namespace {

using methods_test::Create;
using methods_test::TexturedImage;

constexpr double kFx = 500, kBaseline = 0.1, kDepth = 5.0;

StereoCalibration TrackerCalibration() {
  StereoCalibration c;
  c.rectified.fx = kFx;
  c.rectified.fy = kFx;
  c.rectified.cx = 320;
  c.rectified.cy = 240;
  c.rectified.baseline_m = kBaseline;
  c.rectified.width = 640;
  c.rectified.height = 480;
  return c;
}

// Two views of a fronto-parallel plane at kDepth: the second is the first moved by (dx, dy) px.
struct TrackingCase {
  cv::Mat prev_image, image;
  FeatureSet prev, detections;
};

TrackingCase MakeCase(int dx, int dy) {
  const cv::Mat big = TexturedImage(640 + 160, 480 + 80, 21);
  TrackingCase c;
  // A scene point at big (X, Y) is at (X - 80, Y - 40) in prev and (X - 80 + dx, Y - 40 + dy) in
  // the current image.
  c.prev_image = big(cv::Rect(80, 40, 640, 480)).clone();
  c.image = big(cv::Rect(80 - dx, 40 - dy, 640, 480)).clone();
  ParamValues p;
  p.Set("n_features", int64_t{500});
  p.Set("n_levels", int64_t{1});  // integer keypoints: the shift is exact
  auto orb = Create<Detector>("orb", p);
  orb->Detect(c.prev_image, cv::Mat(), 500, &c.prev);
  orb->Detect(c.image, cv::Mat(), 500, &c.detections);
  const StereoCalibration k = TrackerCalibration();
  for (size_t i = 0; i < c.prev.size(); ++i) {
    Feature& f = c.prev.features[i];
    f.id = 1000 + static_cast<int64_t>(i);
    f.track_length = 3;
    f.has_point = true;
    f.cam_point = Eigen::Vector3d((f.left.x - k.rectified.cx) / kFx * kDepth,
                                  (f.left.y - k.rectified.cy) / kFx * kDepth, kDepth);
  }
  return c;
}

struct Outcome {
  FeatureSet tracked;
  int at_shift = 0;  // tracked features exactly at prev + (dx, dy)
};

Outcome RunTracker(const TrackingCase& c, int dx, int dy, const ParamValues& params,
                   std::optional<Eigen::Isometry3d> prior) {
  const StereoCalibration calib = TrackerCalibration();
  auto tracker = Create<Tracker>("descriptor", params);
  TrackInput in;
  in.prev_image = &c.prev_image;
  in.image = &c.image;
  in.prev = &c.prev;
  in.detections = &c.detections;
  in.calibration = &calib;
  in.cam_prev_from_cam_cur_prior = prior;
  Outcome o;
  tracker->Track(in, &o.tracked);
  for (const Feature& f : o.tracked.features) {
    const Feature& p = c.prev.features[f.id - 1000];
    if (std::abs(f.left.x - p.left.x - dx) < 0.01f && std::abs(f.left.y - p.left.y - dy) < 0.01f)
      ++o.at_shift;
  }
  return o;
}

TEST(DescriptorTracker, FollowsAKnownTranslationAndKeepsIds) {
  const int dx = 7, dy = -4;
  const TrackingCase c = MakeCase(dx, dy);
  ASSERT_GT(c.prev.size(), 300u);
  const Outcome o = RunTracker(c, dx, dy, ParamValues{}, std::nullopt);
  const int n = static_cast<int>(o.tracked.size());
  EXPECT_GT(n, static_cast<int>(c.prev.size()) * 6 / 10) << "tracked " << n;
  EXPECT_GE(o.at_shift, n * 98 / 100) << o.at_shift << " of " << n << " at the true shift";
  ASSERT_EQ(o.tracked.descriptors.rows, n);
  std::set<int64_t> ids;
  for (int i = 0; i < n; ++i) {
    const Feature& f = o.tracked.features[i];
    ASSERT_GE(f.id, 1000);
    ASSERT_LT(f.id, 1000 + static_cast<int64_t>(c.prev.size()));
    EXPECT_TRUE(ids.insert(f.id).second) << "id " << f.id << " output twice";
    EXPECT_TRUE(f.tracked);
    EXPECT_EQ(f.track_length, 4);
    EXPECT_EQ(f.origin, FeatureOrigin::kTracked);
    EXPECT_FALSE(f.has_right);
    EXPECT_FALSE(f.has_point);
    ASSERT_EQ(f.descriptor_row, i);
    // The descriptor row is the current detection's (same position): compare with it.
    bool found = false;
    for (const Feature& d : c.detections.features) {
      if (d.left == f.left) {
        found = cv::norm(c.detections.descriptors.row(d.descriptor_row),
                         o.tracked.descriptors.row(i), cv::NORM_HAMMING) == 0;
        break;
      }
    }
    EXPECT_TRUE(found) << "descriptor of feature " << i << " is not its detection's";
  }
}

TEST(DescriptorTracker, OdometryPriorCentresTheSearch) {
  // A 60 px shift: outside a 30 px window around the previous position, inside a 20 px window
  // around the prediction. The camera moved -0.6 m along x, so points at 5 m move +60 px.
  const int dx = 60, dy = 0;
  const TrackingCase c = MakeCase(dx, dy);
  ParamValues p;
  p.Set("no_prior_radius_px", 30.0);
  const Outcome blind = RunTracker(c, dx, dy, p, std::nullopt);
  Eigen::Isometry3d prior = Eigen::Isometry3d::Identity();
  prior.translation() = Eigen::Vector3d(-dx * kDepth / kFx, 0, 0);
  const Outcome guided = RunTracker(c, dx, dy, p, prior);
  EXPECT_LT(blind.at_shift, static_cast<int>(c.prev.size()) / 20);
  EXPECT_GT(guided.at_shift, static_cast<int>(c.prev.size()) / 2);
  EXPECT_GE(guided.at_shift, static_cast<int>(guided.tracked.size()) * 98 / 100);
  // The prior also predicts the disparity: fx * b / z with the point still at 5 m.
  for (const Feature& f : guided.tracked.features) {
    EXPECT_NEAR(f.predicted_disparity_px, kFx * kBaseline / kDepth, 1e-3);
  }
}

TEST(DescriptorTracker, NeedsDescriptors) {
  auto tracker = Create<Tracker>("descriptor");
  FeatureSet prev, det;
  prev.features.resize(3);
  det.features.resize(3);
  TrackInput in;
  in.prev = &prev;
  in.detections = &det;
  FeatureSet out;
  EXPECT_THROW(tracker->Track(in, &out), Error);
}

}  // namespace
}  // namespace stereobench
