// pnp_ransac on synthetic 3D-2D correspondences with a known pose and a known outlier fraction.
#include "methods_test_util.h"
#include "tests/common/geometry.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace stereobench {
namespace {

using test::RotationErrorDeg;

using methods_test::Create;

StereoCalibration PnpCalibration() {
  StereoCalibration c;
  c.rectified.fx = 700;
  c.rectified.fy = 700;
  c.rectified.cx = 620;
  c.rectified.cy = 188;
  c.rectified.baseline_m = 0.5;
  c.rectified.width = 1241;
  c.rectified.height = 376;
  return c;
}

Eigen::Isometry3d TruePose() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(5.0 * M_PI / 180, Eigen::Vector3d(0.2, 1.0, 0.1).normalized())
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.2, -0.05, 0.8);
  return t;
}

// `n` points in front of the previous camera, seen again by the current one at
// cam_prev_from_cam_cur = TruePose(); a fraction `outliers` get a random pixel instead.
void MakeCorrespondences(int n, double outliers, uint32_t seed, FeatureSet* prev, FeatureSet* cur,
                         int* n_outliers) {
  const StereoCalibration calib = PnpCalibration();
  const PinholeStereo& k = calib.rectified;
  const Eigen::Isometry3d cur_from_prev = TruePose().inverse();
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> ux(-6, 6), uy(-2, 2), uz(5, 30), u01(0, 1);
  std::uniform_real_distribution<float> px(0, static_cast<float>(k.width)),
      py(0, static_cast<float>(k.height));
  std::normal_distribution<float> noise(0, 0.3f);
  *n_outliers = 0;
  for (int i = 0; i < n;) {
    const Eigen::Vector3d p_prev(ux(gen), uy(gen), uz(gen));
    const Eigen::Vector3d p_cur = cur_from_prev * p_prev;
    const cv::Point2f uv(static_cast<float>(k.fx * p_cur.x() / p_cur.z() + k.cx),
                         static_cast<float>(k.fy * p_cur.y() / p_cur.z() + k.cy));
    if (uv.x < 0 || uv.y < 0 || uv.x >= k.width || uv.y >= k.height) continue;
    Feature a;
    a.id = 7 * i + 3;
    a.has_point = true;
    a.cam_point = p_prev;
    prev->features.push_back(a);
    Feature b;
    b.id = a.id;
    b.tracked = true;
    b.origin = FeatureOrigin::kTracked;
    if (i < static_cast<int>(std::lround(outliers * n))) {
      b.left = cv::Point2f(px(gen), py(gen));
      ++*n_outliers;
    } else {
      b.left = uv + cv::Point2f(noise(gen), noise(gen));
    }
    cur->features.push_back(b);
    ++i;
  }
  // A current feature that is not tracked and one whose id is unknown: both must be ignored.
  Feature fresh;
  fresh.id = -1;
  fresh.left = cv::Point2f(10, 10);
  cur->features.push_back(fresh);
  Feature unknown;
  unknown.id = 999999;
  unknown.tracked = true;
  cur->features.push_back(unknown);
}

// One pnp_ransac estimate with `params` from the correspondences prev -> cur, on PnpCalibration().
MotionEstimate EstimateOnce(const ParamValues& params, const FeatureSet& prev,
                            const FeatureSet& cur) {
  const StereoCalibration calib = PnpCalibration();
  StereoFrame frame;
  frame.calibration = &calib;
  EstimatorInput in;
  in.frame = &frame;
  in.prev = &prev;
  in.cur = &cur;
  return Create<Estimator>("pnp_ransac", params)->Estimate(in);
}

void ExpectRecoversPose(const ParamValues& params) {
  FeatureSet prev, cur;
  int n_outliers = 0;
  MakeCorrespondences(200, 0.3, 9, &prev, &cur, &n_outliers);
  const MotionEstimate m = EstimateOnce(params, prev, cur);
  ASSERT_TRUE(m.valid) << m.reason;
  EXPECT_LT(RotationErrorDeg(m.cam_prev_from_cam_cur, TruePose()), 0.1);
  EXPECT_LT((m.cam_prev_from_cam_cur.translation() - TruePose().translation()).norm(), 0.01);
  // Inliers: the 140 clean correspondences (a random pixel can land near its true one rarely).
  EXPECT_GE(m.inliers, 200 - n_outliers - 3);
  EXPECT_LE(m.inliers, 200 - n_outliers + 3);
  EXPECT_LT(m.fitness, 1.0);  // RMS px of the inliers; the noise is 0.3 px per axis
  ASSERT_TRUE(m.has_covariance);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(m.covariance);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  // 1 px noise, 140 points at 5-30 m: translation sigma is centimetres, not metres.
  EXPECT_LT(std::sqrt(m.covariance(2, 2)), 0.2);
}

TEST(PnpRansac, RecoversAKnownPoseWith30PercentOutliers) { ExpectRecoversPose(ParamValues{}); }

TEST(PnpRansac, RecoversAKnownPoseWithAp3pAndCauchy) {
  ParamValues p;
  p.Set("method", std::string("ap3p"));
  p.Set("loss", std::string("cauchy"));
  ExpectRecoversPose(p);
}

// Stereo depth from a noisy disparity: its error grows as z^2. Here every point's depth is off by
// 1.5 standard deviations of 0.5 px of disparity, long or short at random (the pixels have 0.3 px
// of noise), over six scenes: weighting each point by its depth uncertainty (disparity_sigma_px)
// must give a smaller translation error in every scene and in sum than pixel noise alone, and a
// covariance that admits the depth-driven uncertainty.
TEST(PnpRansac, DepthUncertaintyWeightingResistsDepthErrors) {
  const StereoCalibration calib = PnpCalibration();
  const PinholeStereo& k = calib.rectified;
  double error[2] = {0, 0};
  double sigma_tz[2] = {0, 0};
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    FeatureSet prev, cur;
    int n_outliers = 0;
    MakeCorrespondences(300, 0.0, seed, &prev, &cur, &n_outliers);
    std::mt19937 gen(100 + seed);
    std::uniform_int_distribution<int> sign(0, 1);
    for (Feature& f : prev.features) {
      const double z = f.cam_point.z();
      const double sigma_z = z * z * 0.5 / (k.fx * k.baseline_m);
      f.cam_point *= (z + (sign(gen) ? 1.5 : -1.5) * sigma_z) / z;  // along the viewing ray
    }
    double scene_error[2] = {0, 0};
    for (int weighted = 0; weighted < 2; ++weighted) {
      ParamValues p;
      p.Set("disparity_sigma_px", weighted ? 0.5 : 0.0);
      p.Set("reprojection_error_px", 20.0);  // every point is an inlier: the weights decide
      const MotionEstimate m = EstimateOnce(p, prev, cur);
      ASSERT_TRUE(m.valid) << m.reason;
      ASSERT_TRUE(m.has_covariance);
      const double e = (m.cam_prev_from_cam_cur.translation() - TruePose().translation()).norm();
      scene_error[weighted] = e;
      error[weighted] += e;
      sigma_tz[weighted] += std::sqrt(m.covariance(2, 2));
    }
    EXPECT_LT(scene_error[1], scene_error[0]) << "scene " << seed;
  }
  // Measured: 21.1 mm against 25.8 mm over the six scenes, better in each.
  EXPECT_LT(error[1], 0.9 * error[0]) << "pixel-only " << error[0] << " m, weighted " << error[1];
  EXPECT_GT(sigma_tz[1], sigma_tz[0]);
}

TEST(PnpRansac, InvalidWithAReason) {
  auto est = Create<Estimator>("pnp_ransac");
  const StereoCalibration calib = PnpCalibration();
  StereoFrame frame;
  frame.calibration = &calib;
  FeatureSet empty, prev, cur;
  EstimatorInput in;
  in.frame = &frame;
  in.prev = &empty;
  in.cur = &cur;
  MotionEstimate first = est->Estimate(in);
  EXPECT_FALSE(first.valid);
  EXPECT_FALSE(first.reason.empty());
  int n_outliers = 0;
  MakeCorrespondences(5, 0.0, 1, &prev, &cur, &n_outliers);  // below min_points = 6
  in.prev = &prev;
  const MotionEstimate few = est->Estimate(in);
  EXPECT_FALSE(few.valid);
  EXPECT_NE(few.reason.find("too few"), std::string::npos) << few.reason;
  // All outliers: RANSAC finds no consensus of min_inliers.
  FeatureSet prev2, cur2;
  MakeCorrespondences(100, 1.0, 2, &prev2, &cur2, &n_outliers);
  in.prev = &prev2;
  in.cur = &cur2;
  const MotionEstimate junk = est->Estimate(in);
  EXPECT_FALSE(junk.valid);
  EXPECT_FALSE(junk.reason.empty());
}

}  // namespace
}  // namespace stereobench
