// icp_map on synthetic 3D feature points: a known rigid motion between two frames, and a long
// drive along a corridor during which the map must stay bounded and the pose must not drift.
#include "methods_test_util.h"
#include "plugins/estimators/icp_map/point_tree.h"
#include "tests/common/geometry.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <vector>

namespace stereobench {
namespace {

using test::RotationErrorDeg;

using methods_test::Create;

// The features of one frame: world points (first camera frame) seen from `first_from_cam`,
// within the field of view and depth range, with Gaussian noise of `sigma_m`. `kept` (when
// given) plays tracker and detector: the points of the previous frame still in view are kept, and
// random visible ones replace the lost ones up to `max_points`.
FeatureSet View(const std::vector<Eigen::Vector3d>& world, const Eigen::Isometry3d& first_from_cam,
                double sigma_m, std::mt19937* gen, size_t max_points = 100000,
                std::vector<int>* kept = nullptr) {
  std::normal_distribution<double> noise(0, sigma_m);
  const Eigen::Isometry3d cam_from_first = first_from_cam.inverse();
  auto visible = [&](int i) {
    const Eigen::Vector3d p = cam_from_first * world[i];
    return p.z() > 0.5 && p.z() < 12 && std::abs(p.x()) < 0.8 * p.z() &&
           std::abs(p.y()) < 0.6 * p.z();
  };
  std::vector<int> chosen;
  if (kept != nullptr) {
    for (int i : *kept) {
      if (visible(i) && chosen.size() < max_points) chosen.push_back(i);
    }
  }
  std::vector<char> taken(world.size(), 0);
  for (int i : chosen) taken[i] = 1;
  std::vector<int> fresh;
  for (int i = 0; i < static_cast<int>(world.size()); ++i) {
    if (!taken[i] && visible(i)) fresh.push_back(i);
  }
  std::shuffle(fresh.begin(), fresh.end(), *gen);
  for (size_t k = 0; k < fresh.size() && chosen.size() < max_points; ++k)
    chosen.push_back(fresh[k]);
  if (kept != nullptr) *kept = chosen;
  FeatureSet s;
  for (int i : chosen) {
    Feature f;
    f.id = i;
    f.has_point = true;
    f.cam_point =
        cam_from_first * world[i] + Eigen::Vector3d(noise(*gen), noise(*gen), noise(*gen));
    s.features.push_back(f);
  }
  return s;
}

MotionEstimate Step(Estimator* est, const FeatureSet& prev, const FeatureSet& cur,
                    std::optional<Eigen::Isometry3d> prior) {
  EstimatorInput in;
  in.prev = &prev;
  in.cur = &cur;
  in.cam_prev_from_cam_cur_prior = prior;
  return est->Estimate(in);
}

// One frame of Drive: the estimate, the true and the odometry pose change, the map's size after.
struct DriveFrame {
  MotionEstimate estimate;
  Eigen::Isometry3d truth;                 // first camera frame <- this frame
  std::optional<Eigen::Isometry3d> prior;  // odometry, none on the first frame
  size_t map_points = 0;
};

// The camera drives `frames` frames of `step` through `world`: each frame's features (View, 1 cm
// noise, up to `max_points`, tracked ones kept) go to `est` with an odometry prior whose
// translation is the step's scaled by a draw of `slip`.
std::vector<DriveFrame> Drive(Estimator* est, const std::vector<Eigen::Vector3d>& world,
                              const Eigen::Isometry3d& step, int frames, size_t max_points,
                              std::uniform_real_distribution<double> slip, std::mt19937* gen,
                              const std::function<void(FeatureSet*)>& edit = nullptr) {
  std::vector<DriveFrame> out;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  FeatureSet prev;
  std::vector<int> kept;
  for (int t = 0; t < frames; ++t) {
    if (t > 0) truth = truth * step;
    FeatureSet cur = View(world, truth, 0.01, gen, max_points, &kept);
    if (edit) edit(&cur);
    DriveFrame f;
    f.truth = truth;
    if (t > 0) {
      Eigen::Isometry3d odo = step;
      odo.translation() *= slip(*gen);
      f.prior = odo;
    }
    f.estimate = Step(est, prev, cur, f.prior);
    f.map_points = est->MapPoints().size();
    out.push_back(f);
    prev = std::move(cur);
  }
  return out;
}

TEST(IcpMap, RecoversAKnownRigidMotion) {
  std::mt19937 gen(4);
  std::uniform_real_distribution<double> ux(-4, 4), uy(-2, 2), uz(1, 10);
  std::vector<Eigen::Vector3d> world(800);
  for (auto& w : world) w = Eigen::Vector3d(ux(gen), uy(gen), uz(gen));
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();  // cam0_from_cam1
  motion.linear() =
      Eigen::AngleAxisd(3.0 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  motion.translation() = Eigen::Vector3d(0.1, 0.0, 0.3);
  const FeatureSet f0 = View(world, Eigen::Isometry3d::Identity(), 0.005, &gen);
  const FeatureSet f1 = View(world, motion, 0.005, &gen);
  ASSERT_GT(f1.size(), 300u);

  // The prior is odometry-like: off by 4 cm and 1 degree.
  Eigen::Isometry3d prior = motion;
  prior.translation() += Eigen::Vector3d(0.03, -0.01, 0.025);
  prior.linear() = prior.linear() *
                   Eigen::AngleAxisd(1.0 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();

  auto est = Create<Estimator>("icp_map");
  const MotionEstimate first = Step(est.get(), FeatureSet{}, f0, std::nullopt);
  EXPECT_FALSE(first.valid);
  EXPECT_GT(est->MapPoints().size(), 100u);
  const MotionEstimate m = Step(est.get(), f0, f1, prior);
  ASSERT_TRUE(m.valid) << m.reason;
  EXPECT_LT((m.cam_prev_from_cam_cur.translation() - motion.translation()).norm(), 0.01);
  EXPECT_LT(RotationErrorDeg(m.cam_prev_from_cam_cur, motion), 0.2);
  EXPECT_GT(m.inliers, static_cast<int>(f1.size()) * 8 / 10);
  EXPECT_LT(m.fitness, 0.001);  // m^2: noise of 5 mm per axis in both frames
}

TEST(IcpMap, MapStaysBoundedOnALongDrive) {
  // A corridor 80 m long; the camera drives 0.2 m per frame along its z axis for 200 frames.
  std::mt19937 gen(8);
  std::uniform_real_distribution<double> ux(-3, 3), uy(-1.5, 1.5), uz(0, 60);
  std::vector<Eigen::Vector3d> world(20000);
  for (auto& w : world) w = Eigen::Vector3d(ux(gen), uy(gen), uz(gen));
  ParamValues p;
  p.Set("max_points", int64_t{4000});
  auto est = Create<Estimator>("icp_map", p);
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.translation() = Eigen::Vector3d(0, 0, 0.2);
  const int frames = 200;
  // Odometry: +-10 % of the step.
  const std::vector<DriveFrame> drive = Drive(
      est.get(), world, step, frames, 400, std::uniform_real_distribution<double>(0.9, 1.1), &gen);
  Eigen::Isometry3d estimate = Eigen::Isometry3d::Identity();
  int valid = 0;
  for (int t = 0; t < frames; ++t) {
    const DriveFrame& f = drive[t];
    if (f.estimate.valid) {
      ++valid;
      estimate = estimate * f.estimate.cam_prev_from_cam_cur;
    } else if (f.prior) {
      estimate = estimate * *f.prior;
    }
    ASSERT_LE(f.map_points, 4000u) << "frame " << t;
  }
  const Eigen::Isometry3d truth = drive.back().truth;
  EXPECT_GE(valid, frames * 9 / 10);
  // 40 m driven; the odometry alone would be off by up to 10 % per step.
  EXPECT_LT((estimate.translation() - truth.translation()).norm(), 0.1)
      << "estimate " << estimate.translation().transpose() << " truth "
      << truth.translation().transpose();
  // The map covers the recent part of the corridor: points near the last pose.
  int near = 0;
  for (const Eigen::Vector3d& q : est->MapPoints()) near += (q - truth.translation()).norm() < 12;
  EXPECT_GT(near, 1000);
}

// The bounding-box crop is a speed-up only: with it (box_margin_m 1, the default), with a margin
// so small that every alignment moves a point past it and runs again on the whole crop (0.01),
// and without it (0), a drive gives the same poses to the bit. A box not grown by the
// correspondence distance changes them from frame 14, and so did a rerun that reused the first
// run's ICP object (PCL's convergence criteria keep state between alignments).
TEST(IcpMap, BoundingBoxCropGivesTheSameResult) {
  std::mt19937 world_gen(12);
  std::uniform_real_distribution<double> ux(-6, 6), uy(-1.5, 1.5), uz(0, 40);
  std::vector<Eigen::Vector3d> world(12000);
  for (auto& w : world) w = Eigen::Vector3d(ux(world_gen), uy(world_gen), uz(world_gen));
  std::vector<std::vector<Eigen::Isometry3d>> runs;
  for (double margin : {1.0, 0.01, 0.0}) {
    ParamValues p;
    p.Set("box_margin_m", margin);
    auto est = Create<Estimator>("icp_map", p);
    std::mt19937 gen(3);  // the same features and odometry for every margin
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()).toRotationMatrix();
    step.translation() = Eigen::Vector3d(0.02, 0, 0.4);
    std::vector<Eigen::Isometry3d> poses;
    int valid = 0;
    for (const DriveFrame& f : Drive(est.get(), world, step, 30, 500,
                                     std::uniform_real_distribution<double>(0.85, 1.15), &gen)) {
      valid += f.estimate.valid;
      poses.push_back(f.estimate.valid ? f.estimate.cam_prev_from_cam_cur
                                       : Eigen::Isometry3d::Identity());
    }
    EXPECT_GE(valid, 25) << "margin " << margin;
    runs.push_back(poses);
  }
  for (size_t r = 1; r < runs.size(); ++r) {
    for (size_t t = 0; t < runs[0].size(); ++t) {
      ASSERT_EQ(runs[r][t].matrix(), runs[0][t].matrix()) << "run " << r << " frame " << t;
    }
  }
}

// A point given twice (two features at one position: ORB's pyramid levels, then block matching)
// is one point: appending near-copies (1 um off) of 40 features a frame changes no estimate and
// no map point, to the bit; copies 2 mm off are points of their own.
TEST(IcpMap, RepeatedPointsCountOnce) {
  std::mt19937 world_gen(21);
  std::uniform_real_distribution<double> ux(-6, 6), uy(-1.5, 1.5), uz(0, 30);
  std::vector<Eigen::Vector3d> world(8000);
  for (auto& w : world) w = Eigen::Vector3d(ux(world_gen), uy(world_gen), uz(world_gen));
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()).toRotationMatrix();
  step.translation() = Eigen::Vector3d(0.02, 0, 0.4);
  auto copies = [](double offset_m) {
    return [offset_m](FeatureSet* s) {
      const size_t n = s->features.size();
      for (size_t i = 0; i < 40 && i < n; ++i) {
        Feature f = s->features[i];
        f.cam_point += Eigen::Vector3d(offset_m, -offset_m, offset_m);
        s->features.push_back(f);
      }
    };
  };
  struct Run {
    std::vector<DriveFrame> frames;
    std::vector<Eigen::Vector3d> map;
  };
  auto run = [&](const std::function<void(FeatureSet*)>& edit) {
    auto est = Create<Estimator>("icp_map");
    std::mt19937 gen(4);
    Run r;
    r.frames = Drive(est.get(), world, step, 15, 400,
                     std::uniform_real_distribution<double>(0.9, 1.1), &gen, edit);
    r.map = est->MapPoints();
    return r;
  };
  const Run plain = run(nullptr), near = run(copies(1e-6)), apart = run(copies(2e-3));
  int valid = 0;
  for (size_t t = 0; t < plain.frames.size(); ++t) {
    const MotionEstimate& a = plain.frames[t].estimate;
    const MotionEstimate& b = near.frames[t].estimate;
    valid += a.valid;
    ASSERT_EQ(a.valid, b.valid) << "frame " << t;
    EXPECT_EQ(a.used, b.used) << "frame " << t;
    EXPECT_EQ(apart.frames[t].estimate.used, a.used + 40) << "frame " << t;
    if (a.valid) {
      ASSERT_EQ(a.cam_prev_from_cam_cur.matrix(), b.cam_prev_from_cam_cur.matrix()) << t;
    }
  }
  EXPECT_GE(valid, 12);
  EXPECT_EQ(plain.map, near.map);
}

// The ICP's nearest-neighbour search against brute force: random clouds of many sizes (around
// the leaf size of 32 and the vector step of 16 too), with repeated points and a flat cloud (one
// axis without spread), bounds from none to tight, and a bound equal to a point's distance
// (inclusive). Equally near points: the first in the array. Leaves scanned one point at a time
// and, where the CPU has AVX-512, sixteen at a time.
TEST(PointTree, NearestEqualsBruteForce) {
  using icp_detail::PointTree;
  using icp_detail::SquaredDistance;
  std::mt19937 gen(8);
  std::uniform_real_distribution<float> u(-3, 3);
  for (int n : {0, 1, 2, 8, 9, 15, 16, 17, 31, 32, 33, 100, 1000, 5000}) {
    for (int variant = 0; variant < 4; ++variant) {
      const bool flat = variant % 2 == 1, vector_scan = variant >= 2;
      std::vector<float> xyz(3 * n);
      for (int i = 0; i < n; ++i) {
        for (int a = 0; a < 3; ++a) xyz[3 * i + a] = (flat && a == 2) ? 1.0f : u(gen);
        if (i % 7 == 3) std::copy(&xyz[3 * (i / 2)], &xyz[3 * (i / 2)] + 3, &xyz[3 * i]);
      }
      PointTree tree;
      tree.UseVectorLeafScan(vector_scan);
      tree.Build(xyz.data(), n);
      ASSERT_EQ(tree.size(), static_cast<size_t>(n));
      for (int k = 0; k < 300; ++k) {
        float q[3] = {u(gen), u(gen), flat && k % 2 ? 1.0f : u(gen)};
        if (n > 0 && k % 5 == 0) std::copy(&xyz[3 * (k % n)], &xyz[3 * (k % n)] + 3, q);
        const float bounds[] = {std::numeric_limits<float>::infinity(), 0.25f, 0.01f,
                                n > 0 ? SquaredDistance(q, &xyz[3 * (k % n)]) : 1.0f};
        for (float bound : bounds) {
          int expected = -1;
          float expected_sq = bound;
          for (int i = 0; i < n; ++i) {
            const float d = SquaredDistance(q, &xyz[3 * i]);
            if (d < expected_sq || (expected < 0 && d == expected_sq)) {
              expected = i;
              expected_sq = d;
            }
          }
          float sq = -1;
          const int got = tree.Nearest(q, bound, &sq);
          ASSERT_EQ(got, expected) << "n " << n << " flat " << flat << " vector " << vector_scan
                                   << " query " << k << " bound " << bound;
          if (got >= 0) {
            EXPECT_EQ(sq, expected_sq);
          }
        }
      }
    }
  }
}

// Within against brute force: the same points (here sorted; the order is the tree's), radii from
// none to all, a radius equal to a point's distance (inclusive), both leaf scans.
TEST(PointTree, WithinEqualsBruteForce) {
  using icp_detail::PointTree;
  using icp_detail::SquaredDistance;
  std::mt19937 gen(10);
  std::uniform_real_distribution<float> u(-2, 2);
  for (int n : {0, 1, 16, 17, 33, 700, 4000}) {
    std::vector<float> xyz(3 * n);
    for (float& v : xyz) v = u(gen);
    for (bool vector_scan : {false, true}) {
      PointTree tree;
      tree.UseVectorLeafScan(vector_scan);
      tree.Build(xyz.data(), n);
      for (int k = 0; k < 100; ++k) {
        const float q[3] = {u(gen), u(gen), u(gen)};
        for (float radius_sq :
             {0.0f, 0.01f, 0.3f, 100.0f, n > 0 ? SquaredDistance(q, &xyz[3 * (k % n)]) : 1.0f}) {
          std::vector<int> expected, got;
          for (int i = 0; i < n; ++i) {
            if (SquaredDistance(q, &xyz[3 * i]) <= radius_sq) expected.push_back(i);
          }
          tree.Within(q, radius_sq, &got);
          std::sort(got.begin(), got.end());
          ASSERT_EQ(got, expected) << "n " << n << " vector " << vector_scan << " query " << k
                                   << " radius^2 " << radius_sq;
        }
      }
    }
  }
}

// The candidate caches against the plain tree: queries that drift in small steps (the cache
// reused) and now and then jump (collected again), many starting on a point (distance 0) or with
// nothing within the distance, some with a bound on the distance from the caller; the same
// answers and squared distances, step by step.
TEST(PointTree, MovingNearestEqualsTheTreesAnswer) {
  using icp_detail::MovingNearest;
  using icp_detail::PointTree;
  std::mt19937 gen(9);
  std::uniform_real_distribution<float> u(-2, 2), step(-0.02f, 0.02f);
  const int n = 3000;
  std::vector<float> xyz(3 * n);
  for (float& v : xyz) v = u(gen);
  for (int i = 10; i < 20; ++i) std::copy(&xyz[0], &xyz[3], &xyz[3 * i]);  // ties
  PointTree tree;
  tree.Build(xyz.data(), n);
  const float max_dist = 0.15f;
  MovingNearest moving;
  moving.Reset(&tree, 200, max_dist, 0.1f * max_dist);
  std::vector<float> q(3 * 200);
  for (int i = 0; i < 200; ++i) {
    for (int a = 0; a < 3; ++a) q[3 * i + a] = i % 4 == 0 ? xyz[3 * i + a] : u(gen) * 1.2f;
  }
  int found = 0;
  for (int it = 0; it < 40; ++it) {
    for (int i = 0; i < 200; ++i) {
      float* p = &q[3 * i];
      if (it > 0) {
        for (int a = 0; a < 3; ++a) p[a] += (it % 13 == 0 ? 10 : 1) * step(gen);
      }
      float expected_sq = -1, sq = -1;
      const int expected = tree.Nearest(p, max_dist * max_dist, &expected_sq);
      // Every third query with a hint: a point's squared distance as the caller knows it, a
      // little above the nearest one's (as the reciprocal check's).
      const float hint = expected >= 0 && i % 3 == 0
                             ? (std::sqrt(expected_sq) + 0.01f) * (std::sqrt(expected_sq) + 0.01f)
                             : std::numeric_limits<float>::infinity();
      const int got = moving.Nearest(i, p, &sq, hint);
      ASSERT_EQ(got, expected) << "iteration " << it << " query " << i;
      if (got >= 0) {
        ASSERT_EQ(sq, expected_sq) << "iteration " << it << " query " << i;
        ++found;
      }
    }
  }
  EXPECT_GT(found, 200 * 40 / 4);       // not only "none"
  EXPECT_LT(found, 200 * 40 * 9 / 10);  // and not only found
}

TEST(IcpMap, InvalidWhenTooFewPoints) {
  auto est = Create<Estimator>("icp_map");
  FeatureSet few;
  for (int i = 0; i < 5; ++i) {
    Feature f;
    f.has_point = true;
    f.cam_point = Eigen::Vector3d(i, 0, 3);
    few.features.push_back(f);
  }
  Step(est.get(), FeatureSet{}, few, std::nullopt);
  const MotionEstimate m = Step(est.get(), few, few, std::nullopt);
  EXPECT_FALSE(m.valid);
  EXPECT_NE(m.reason.find("too few"), std::string::npos) << m.reason;
}

}  // namespace
}  // namespace stereobench
