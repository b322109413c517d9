// rigid_3d3d: a known rigid motion from points with 30% gross outliers; too few points.
// mean_shift: the inlier mean of shifts with a known fraction of outliers beyond 0.40 m.
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace stereobench {
namespace {

using test::Make;

Feature PointFeature(int64_t id, const Eigen::Vector3d& p) {
  Feature f;
  f.id = id;
  f.cam_point = p;
  f.has_point = true;
  return f;
}

Eigen::Isometry3d KnownMotion() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::AngleAxisd(5.0 * M_PI / 180, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).matrix();
  t.translation() = Eigen::Vector3d(0.10, -0.05, 0.50);
  return t;
}

// prev/cur feature sets: cur points random in front of the camera, prev = T * cur + noise;
// the first `outliers` ids get a gross error of 0.5..2 m in a random direction.
void MakeRigidScene(int n, int outliers, double noise_m, FeatureSet* prev, FeatureSet* cur) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-3, 3), uy(-1, 1), uz(2, 10), mag(0.5, 2.0);
  std::normal_distribution<double> noise(0, noise_m), dir(0, 1);
  const Eigen::Isometry3d t = KnownMotion();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_cur(ux(rng), uy(rng), uz(rng));
    Eigen::Vector3d p_prev = t * p_cur + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (i < outliers) {
      p_prev += mag(rng) * Eigen::Vector3d(dir(rng), dir(rng), dir(rng)).normalized();
    }
    cur->features.push_back(PointFeature(i, p_cur));
    prev->features.push_back(PointFeature(i, p_prev));
  }
  // Order must not matter, ids do; extra features without a partner must be ignored.
  std::shuffle(prev->features.begin(), prev->features.end(), rng);
  prev->features.push_back(PointFeature(1000, Eigen::Vector3d(0, 0, 5)));
  cur->features.push_back(PointFeature(2000, Eigen::Vector3d(1, 0, 5)));
  Feature no_point = PointFeature(3, Eigen::Vector3d(0, 0, 1));
  no_point.id = 3000;
  no_point.has_point = false;
  cur->features.push_back(no_point);
}

TEST(Rigid3d3d, RecoversMotionWithGrossOutliers) {
  FeatureSet prev, cur;
  MakeRigidScene(60, 18, 0.0003, &prev, &cur);  // 30% outliers
  auto est = Make<Estimator>("rigid_3d3d");
  EstimatorInput in;
  in.prev = &prev;
  in.cur = &cur;
  const MotionEstimate m = est->Estimate(in);
  ASSERT_TRUE(m.valid) << m.reason;
  const Eigen::Isometry3d truth = KnownMotion();
  const double rot_err_deg =
      Eigen::AngleAxisd(truth.linear().transpose() * m.cam_prev_from_cam_cur.linear()).angle() *
      180 / M_PI;
  EXPECT_LT(rot_err_deg, 0.1);
  EXPECT_LT((m.cam_prev_from_cam_cur.translation() - truth.translation()).norm(), 0.001);
  EXPECT_EQ(m.used, 60);
  EXPECT_EQ(m.inliers, 42);
  ASSERT_TRUE(m.has_covariance);
  for (int i = 0; i < 6; ++i) EXPECT_GT(m.covariance(i, i), 0.0);
  // The covariance reflects 0.3 mm noise: translation sigma well under a millimetre.
  EXPECT_LT(std::sqrt(m.covariance(0, 0)), 0.001);
}

TEST(Rigid3d3d, EverySampleDrawSucceedsOnSmallSets) {
  // 25 points (the thesis's feature count), 9 outliers: a first sample that fits no point at
  // all must not stop RANSAC early, whatever the sampler's state.
  FeatureSet prev, cur;
  MakeRigidScene(25, 9, 0.0, &prev, &cur);
  auto est = Make<Estimator>("rigid_3d3d");
  EstimatorInput in;
  in.prev = &prev;
  in.cur = &cur;
  for (int call = 0; call < 50; ++call) {
    const MotionEstimate m = est->Estimate(in);
    ASSERT_TRUE(m.valid) << "call " << call << ": " << m.reason;
    EXPECT_EQ(m.inliers, 16);
    EXPECT_TRUE(m.cam_prev_from_cam_cur.isApprox(KnownMotion(), 1e-9));
  }
}

TEST(Rigid3d3d, DepthScaledThresholdKeepsFarPoints) {
  // Points at 20-40 m with depth noise z^2 * 0.2 px / (fx b): a 5 cm fixed threshold rejects
  // most of them, the depth-scaled one keeps them.
  StereoCalibration calib;
  calib.rectified = {700, 700, 600, 180, 0.5, 1241, 376};
  StereoFrame frame;
  frame.calibration = &calib;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-10, 10), uz(20, 40);
  std::normal_distribution<double> unit(0, 1);
  FeatureSet prev, cur;
  const Eigen::Isometry3d t = KnownMotion();
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p(ux(rng), ux(rng) * 0.2, uz(rng));
    const double sz = p.z() * p.z() * 0.2 / (700 * 0.5);
    cur.features.push_back(PointFeature(i, p));
    prev.features.push_back(PointFeature(i, t * p + Eigen::Vector3d(0, 0, sz * unit(rng))));
  }
  EstimatorInput in;
  in.frame = &frame;
  in.prev = &prev;
  in.cur = &cur;
  auto scaled = Make<Estimator>("rigid_3d3d");
  const MotionEstimate a = scaled->Estimate(in);
  ParamValues p;
  p.Set("threshold", std::string("fixed"));
  auto fixed = Make<Estimator>("rigid_3d3d", p);
  const MotionEstimate b = fixed->Estimate(in);
  ASSERT_TRUE(a.valid) << a.reason;
  EXPECT_GE(a.inliers, 48);
  EXPECT_LT(b.inliers, 25);
}

TEST(Rigid3d3d, InverseDepthVarianceWeightingTrustsNearPoints) {
  // 40 near points (2-4 m) and 40 far ones (25-40 m), each with the stereo depth noise
  // z^2 * 0.5 px / (fx b) along z: equal weights let the far points' metre-scale noise into the
  // translation; weighting by the inverse depth variance keeps it at the near points' level.
  StereoCalibration calib;
  calib.rectified = {700, 700, 600, 180, 0.5, 1241, 376};
  StereoFrame frame;
  frame.calibration = &calib;
  const Eigen::Isometry3d t = KnownMotion();
  double err_weighted = 0, err_equal = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::mt19937 rng(100 + trial);
    std::uniform_real_distribution<double> ux(-3, 3), near(2, 4), far(25, 40);
    std::normal_distribution<double> unit(0, 1);
    FeatureSet prev, cur;
    for (int i = 0; i < 80; ++i) {
      const Eigen::Vector3d p(ux(rng), ux(rng) * 0.3, i < 40 ? near(rng) : far(rng));
      const Eigen::Vector3d q = t * p;
      const double sp = p.z() * p.z() * 0.5 / 350, sq = q.z() * q.z() * 0.5 / 350;
      cur.features.push_back(PointFeature(i, p + Eigen::Vector3d(0, 0, sp * unit(rng))));
      prev.features.push_back(PointFeature(i, q + Eigen::Vector3d(0, 0, sq * unit(rng))));
    }
    EstimatorInput in;
    in.frame = &frame;
    in.prev = &prev;
    in.cur = &cur;
    ParamValues equal;
    equal.Set("weighting", std::string("none"));
    const MotionEstimate a = Make<Estimator>("rigid_3d3d")->Estimate(in);
    const MotionEstimate b = Make<Estimator>("rigid_3d3d", equal)->Estimate(in);
    ASSERT_TRUE(a.valid && b.valid);
    err_weighted += (a.cam_prev_from_cam_cur.translation() - t.translation()).norm() / 20;
    err_equal += (b.cam_prev_from_cam_cur.translation() - t.translation()).norm() / 20;
  }
  // Near points alone carry ~1 cm of depth noise; the far ones ~1-2 m.
  EXPECT_LT(err_weighted, 0.03);
  EXPECT_LT(err_weighted * 3, err_equal);
}

TEST(Rigid3d3d, InvalidWithFewerThanThreePoints) {
  FeatureSet prev, cur;
  MakeRigidScene(2, 0, 0.0, &prev, &cur);
  auto est = Make<Estimator>("rigid_3d3d");
  EstimatorInput in;
  in.prev = &prev;
  in.cur = &cur;
  const MotionEstimate m = est->Estimate(in);
  EXPECT_FALSE(m.valid);
  EXPECT_EQ(m.used, 2);
  EXPECT_NE(m.reason.find("at least 3"), std::string::npos) << m.reason;
  FeatureSet empty;
  in.prev = &empty;
  EXPECT_FALSE(est->Estimate(in).valid);
}

// Shifts: `inliers` around `truth` with 1 cm noise, `outliers` at truth + 0.9 m along x (all on
// one side, so the plain mean is pulled by 0.9 * outliers / n).
void MakeShiftScene(int inliers, int outliers, const Eigen::Vector3d& truth, FeatureSet* prev,
                    FeatureSet* cur, Eigen::Vector3d* inlier_mean) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.01);
  std::uniform_real_distribution<double> ux(-2, 2), uz(2, 8);
  *inlier_mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < inliers + outliers; ++i) {
    const Eigen::Vector3d p_cur(ux(rng), ux(rng) * 0.3, uz(rng));
    Eigen::Vector3d shift = truth + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (i >= inliers) shift += Eigen::Vector3d(0.9, 0, 0);
    if (i < inliers) *inlier_mean += shift;
    cur->features.push_back(PointFeature(i, p_cur));
    prev->features.push_back(PointFeature(i, p_cur + shift));
  }
  *inlier_mean /= inliers;
}

TEST(MeanShift, GatedMeanEqualsInlierMean) {
  FeatureSet prev, cur;
  Eigen::Vector3d inlier_mean;
  const Eigen::Vector3d truth(0.05, 0.0, 0.30);
  MakeShiftScene(20, 5, truth, &prev, &cur, &inlier_mean);  // 20% outliers
  auto est = Make<Estimator>("mean_shift");
  EstimatorInput in;
  in.prev = &prev;
  in.cur = &cur;
  const MotionEstimate m = est->Estimate(in);
  ASSERT_TRUE(m.valid) << m.reason;
  EXPECT_LT((m.cam_prev_from_cam_cur.translation() - inlier_mean).norm(), 1e-9);
  EXPECT_TRUE(m.cam_prev_from_cam_cur.linear().isIdentity(0));
  EXPECT_EQ(m.used, 25);
  EXPECT_EQ(m.inliers, 20);
  ASSERT_TRUE(m.has_covariance);
  // Standard error of the mean of 1 cm noise over 20 samples: about 2.2 mm per axis.
  EXPECT_NEAR(std::sqrt(m.covariance(2, 2)), 0.01 / std::sqrt(20.0), 0.0015);
  // Without the gate the 0.9 m outliers would pull x by 0.18 m.
  ParamValues p;
  p.Set("outlier_gate_m", 100.0);
  auto ungated = Make<Estimator>("mean_shift", p);
  const MotionEstimate u = ungated->Estimate(in);
  EXPECT_NEAR(u.cam_prev_from_cam_cur.translation().x() - inlier_mean.x(), 0.9 * 5 / 25, 0.01);
}

TEST(MeanShift, InvalidWithTooFewFeatures) {
  FeatureSet prev, cur;
  Eigen::Vector3d inlier_mean;
  MakeShiftScene(2, 0, Eigen::Vector3d(0, 0, 0.3), &prev, &cur, &inlier_mean);
  auto est = Make<Estimator>("mean_shift");
  EstimatorInput in;
  in.prev = &prev;
  in.cur = &cur;
  const MotionEstimate m = est->Estimate(in);
  EXPECT_FALSE(m.valid);
  EXPECT_FALSE(m.reason.empty());
}

}  // namespace
}  // namespace stereobench
