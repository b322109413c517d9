// The synthetic generator: determinism, the renderer's geometry, the encoder model against
// ground truth, the scenarios' drift, options and the `dataset synth` command.
#include "stereobench/datasets/synthetic.h"

#include "stereobench/datasets/native_format.h"
#include "stereobench/error.h"
#include "stereobench/kinematics.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <cmath>
#include <filesystem>

namespace stereobench {
namespace {

namespace fs = std::filesystem;
using datasets::SyntheticOptions;
using testing_util::ReadAll;
using testing_util::SmallOptions;
using testing_util::TempDir;

TEST(SyntheticRng, DeterministicWithStandardNormals) {
  datasets::Rng a(7), b(7), c(8);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.NextU64(), b.NextU64());
  EXPECT_NE(a.NextU64(), c.NextU64());
  datasets::Rng rng(42);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal();
    sum += x;
    sum2 += x * x;
  }
  // Standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for the variance.
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.015);
}

// Every file of `a` and `b` (recursively) with identical bytes.
void ExpectSameFiles(const std::string& a, const std::string& b) {
  size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(a)) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), a);
    ASSERT_TRUE(fs::exists(fs::path(b) / rel)) << rel;
    EXPECT_EQ(ReadAll(entry.path().string()), ReadAll((fs::path(b) / rel).string())) << rel;
    ++files;
  }
  EXPECT_GE(files, 13u);  // 5 yaml/csv files + 2 x 4 images
}

TEST(Synthetic, SameSeedSameBytesOtherSeedOtherBytes) {
  TempDir tmp;
  const SyntheticOptions o1 = SmallOptions("straight", 1, 4);
  datasets::GenerateSequence(o1, tmp / "a");
  datasets::GenerateSequence(o1, tmp / "b");
  ExpectSameFiles(tmp / "a", tmp / "b");
  datasets::GenerateSequence(SmallOptions("straight", 2, 4), tmp / "c");
  EXPECT_NE(ReadAll(tmp / "a/left/000000.png"), ReadAll(tmp / "c/left/000000.png"));
  EXPECT_NE(ReadAll(tmp / "a/odometry.csv"), ReadAll(tmp / "c/odometry.csv"));
  EXPECT_NE(datasets::SyntheticCacheKey(o1),
            datasets::SyntheticCacheKey(SmallOptions("straight", 2, 4)));
}

TEST(Synthetic, GeneratedSequenceReadsBack) {
  TempDir tmp;
  SyntheticOptions o = SmallOptions("loop", 3, 6);
  datasets::GenerateSequence(o, tmp / "s");
  datasets::NativeReader reader(tmp / "s");
  ASSERT_EQ(reader.frames().size(), 6u);
  const StereoCalibration expected = datasets::SyntheticCalibration(o);
  const PinholeStereo& r = reader.calibration().rectified;
  EXPECT_EQ(r.width, 160);
  EXPECT_EQ(r.height, 120);
  // 60 deg horizontal FOV: fx = 80 / tan(30 deg).
  EXPECT_NEAR(r.fx, 80.0 / std::tan(M_PI / 6), 1e-9);
  EXPECT_EQ(r.fx, expected.rectified.fx);
  EXPECT_EQ(r.baseline_m, 0.12);
  EXPECT_EQ(reader.metadata().at("scenario"), "loop");
  EXPECT_EQ(reader.metadata().at("seed"), "3");
  EXPECT_EQ(reader.metadata().at("odometry_simulated"), "true");
  EXPECT_EQ(reader.metadata().at("parameters.width"), "160");
  cv::Mat left, right;
  reader.LoadImages(5, &left, &right);
  EXPECT_EQ(left.size(), cv::Size(160, 120));
  // 10 Hz frames and 50 Hz encoders: 5 samples per frame window after the first.
  EXPECT_EQ(reader.frames()[5].t_ns, 500000000);
  EXPECT_EQ(reader.OdometryBetween(reader.frames()[4].t_ns, reader.frames()[5].t_ns).size(), 5u);
  EXPECT_EQ(reader.odometry().back().t_ns, reader.frames().back().t_ns);
  // Ground truth at frame time matches the plan.
  const datasets::ScenarioPlan plan = datasets::BuildScenario(o);
  EXPECT_TRUE(
      reader.GroundTruthAt(500000000)->isApprox(datasets::PlanPoseAt(plan, 500000000), 1e-8));
}

// A camera in front of a single textured wall: the renderer's depth is the wall's distance and
// the stereo disparity of the texture is fx * b / Z (found here by block matching a patch).
TEST(SyntheticRenderer, DisparityOfAPlaneAtKnownDepth) {
  SyntheticOptions o = SmallOptions("straight", 1, 1);
  o.width = 320;
  o.height = 240;
  o.image_noise_sigma = 0;
  const datasets::ScenarioPlan plan = datasets::BuildScenario(o);
  datasets::SyntheticWorld world;
  world.textures = plan.world.textures;
  world.texel_m = 0.005;
  const double Z = 2.5;
  datasets::WorldQuad wall;
  wall.axis = 0;  // the plane x = Z, spanning y and z
  wall.position = Z;
  wall.u_min = -5;
  wall.u_max = 5;
  wall.v_min = -5;
  wall.v_max = 5;
  wall.texture = 1;  // the poster texture: dense corners
  world.quads.push_back(wall);
  const StereoCalibration calib = datasets::SyntheticCalibration(o);
  datasets::SyntheticRenderer renderer(calib.rectified, o);
  const Eigen::Isometry3d world_from_left = StereoCalibration::ForwardLookingRobotFromCam(0.0);
  Eigen::Isometry3d left_from_right = Eigen::Isometry3d::Identity();
  left_from_right.translation().x() = o.baseline_m;
  cv::Mat left, right, depth;
  renderer.Render(world, world_from_left, 1.0, 1, &left, &depth);
  renderer.Render(world, world_from_left * left_from_right, 1.0, 2, &right);
  EXPECT_NEAR(depth.at<float>(120, 160), Z, 1e-5);
  EXPECT_NEAR(depth.at<float>(10, 300), Z, 1e-5);  // a fronto-parallel plane: same z everywhere

  const double fx = calib.rectified.fx;
  const double expected_disparity = fx * o.baseline_m / Z;  // 277.1 * 0.12 / 2.5 = 13.3 px
  int checked = 0;
  for (int cy = 40; cy <= 200; cy += 40) {
    for (int cx = 60; cx <= 260; cx += 50) {
      const int half = 7;
      const cv::Mat patch = left(cv::Rect(cx - half, cy - half, 2 * half + 1, 2 * half + 1));
      std::vector<double> cost;
      for (int d = 0; d <= 30; ++d) {
        const cv::Mat cand = right(cv::Rect(cx - d - half, cy - half, 2 * half + 1, 2 * half + 1));
        cost.push_back(cv::norm(patch, cand, cv::NORM_L1));
      }
      const int best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
      if (best == 0 || best == 30) continue;
      if (cv::norm(patch - cv::mean(patch)[0], cv::NORM_L1) < 500) continue;  // flat patch
      const double c0 = cost[best - 1], c1 = cost[best], c2 = cost[best + 1];
      const double sub = best + 0.5 * (c0 - c2) / (c0 - 2 * c1 + c2);
      EXPECT_NEAR(sub, expected_disparity, 0.35) << "patch at " << cx << "," << cy;
      ++checked;
    }
  }
  EXPECT_GE(checked, 15);
}

// The floor seen from a level camera at height h: the ray through row y hits it at depth
// z = h * fy / (y - cy).
TEST(SyntheticRenderer, FloorDepthMatchesCameraHeight) {
  SyntheticOptions o = SmallOptions("loop", 1, 1);
  const datasets::ScenarioPlan plan = datasets::BuildScenario(o);
  const StereoCalibration calib = datasets::SyntheticCalibration(o);
  datasets::SyntheticRenderer renderer(calib.rectified, o);
  // In the middle of the loop room's empty band, looking along +x toward the far wall.
  const Eigen::Isometry3d world_from_robot = PlanarPose(-2.5, -2.0, 0.0);
  cv::Mat image, depth;
  renderer.Render(plan.world, world_from_robot * calib.robot_from_cam, 1.0, 1, &image, &depth);
  const double h = o.camera_height_m;
  for (int y = 100; y < 120; y += 5) {
    const double expected = h * calib.rectified.fy / (y - calib.rectified.cy);
    EXPECT_NEAR(depth.at<float>(y, 80), expected, 1e-4 * expected) << "row " << y;
  }
}

// The textures give both corner detectors and ORB structure, and the features are stable: KLT
// tracks them from one frame to the next onto the position the known motion and the rendered
// depth predict (so the texture does not alias or swim).
TEST(SyntheticRenderer, FeaturesAreFoundAndMoveWithTheGeometry) {
  SyntheticOptions o = SmallOptions("straight", 1, 2);
  o.width = 320;
  o.height = 240;
  const datasets::ScenarioPlan plan = datasets::BuildScenario(o);
  const StereoCalibration calib = datasets::SyntheticCalibration(o);
  const PinholeStereo& cam = calib.rectified;
  datasets::SyntheticRenderer renderer(calib.rectified, o);
  const Eigen::Isometry3d world_from_cam0 = datasets::PlanPoseAt(plan, 0) * calib.robot_from_cam;
  const Eigen::Isometry3d world_from_cam1 =
      datasets::PlanPoseAt(plan, plan.frame_t_ns[1]) * calib.robot_from_cam;
  cv::Mat img0, img1, depth0;
  renderer.Render(plan.world, world_from_cam0, 1.0, 1, &img0, &depth0);
  renderer.Render(plan.world, world_from_cam1, 1.0, 2, &img1);

  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(img0, corners, 500, 0.01, 5);
  EXPECT_GE(corners.size(), 150u);
  std::vector<cv::KeyPoint> keypoints;
  cv::ORB::create(1000)->detect(img0, keypoints);
  EXPECT_GE(keypoints.size(), 500u);

  std::vector<cv::Point2f> tracked;
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(img0, img1, corners, tracked, status, err);
  const Eigen::Isometry3d cam1_from_cam0 = world_from_cam1.inverse() * world_from_cam0;
  int agree = 0;
  for (size_t i = 0; i < corners.size(); ++i) {
    const float z = depth0.at<float>(cvRound(corners[i].y), cvRound(corners[i].x));
    const Eigen::Vector3d p0((corners[i].x - cam.cx) / cam.fx * z,
                             (corners[i].y - cam.cy) / cam.fy * z, z);
    const Eigen::Vector3d p1 = cam1_from_cam0 * p0;
    const cv::Point2f predicted(cam.fx * p1.x() / p1.z() + cam.cx,
                                cam.fy * p1.y() / p1.z() + cam.cy);
    if (status[i] && cv::norm(tracked[i] - predicted) < 1.0) ++agree;
  }
  // Corners on depth edges (box outlines against the wall) move inconsistently; the rest agree.
  EXPECT_GE(agree, static_cast<int>(0.8 * corners.size())) << agree << " of " << corners.size();
}

// The corridor's plain stretch is low-texture: a corner detector finds little on its walls.
TEST(SyntheticRenderer, CorridorHasALowTextureStretch) {
  SyntheticOptions o = SmallOptions("corridor", 1, 0);
  o.width = 320;
  o.height = 240;
  const datasets::ScenarioPlan plan = datasets::BuildScenario(o);
  const StereoCalibration calib = datasets::SyntheticCalibration(o);
  datasets::SyntheticRenderer renderer(calib.rectified, o);
  // The strongest Shi-Tomasi response (minimum eigenvalue of the structure tensor) on the left
  // wall (+y), seen from the corridor's middle so that the whole view is wall.
  auto corner_strength = [&](double x_m) {
    cv::Mat img, eig;
    renderer.Render(plan.world, PlanarPose(x_m, 0.0, M_PI / 2) * calib.robot_from_cam, 1.0, 1,
                    &img);
    cv::cornerMinEigenVal(img(cv::Rect(60, 60, 200, 120)), eig, 5);
    double max_value = 0;
    cv::minMaxLoc(eig, nullptr, &max_value);
    return max_value;
  };
  const double textured = corner_strength(7.0), plain = corner_strength(15.0);
  EXPECT_LT(plain, 0.01 * textured) << "plain " << plain << " textured " << textured;
}

// Exposure drift scales the image by 1 + a * sin(2 pi t / 7 s + phase); blur removes detail.
TEST(Synthetic, ExposureAndBlurOptions) {
  TempDir tmp;
  SyntheticOptions base = SmallOptions("straight", 1, 3);
  base.fps = 1.0;  // frames at 0, 1, 2 s
  base.image_noise_sigma = 0;
  SyntheticOptions exposed = base, blurred = base;
  exposed.exposure_change = 0.3;
  blurred.blur_sigma_px = 1.5;
  datasets::GenerateSequence(base, tmp / "base");
  datasets::GenerateSequence(exposed, tmp / "exposed");
  datasets::GenerateSequence(blurred, tmp / "blurred");
  const cv::Mat a = cv::imread(tmp / "base/left/000002.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat b = cv::imread(tmp / "exposed/left/000002.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat c = cv::imread(tmp / "blurred/left/000002.png", cv::IMREAD_GRAYSCALE);
  const double phase = 0.001 * 2 * M_PI;                                 // seed 1
  const double gain = 1 + 0.3 * std::sin(2 * M_PI * 2.0 / 7.0 + phase);  // 1.29
  // Saturation at 255 pulls the ratio of means slightly below the gain.
  const double ratio = cv::mean(b)[0] / cv::mean(a)[0];
  EXPECT_LT(ratio, gain + 0.01);
  EXPECT_GT(ratio, gain - 0.08);
  cv::Mat lap_a, lap_c;
  cv::Laplacian(a, lap_a, CV_32F);
  cv::Laplacian(c, lap_c, CV_32F);
  cv::Scalar mean, sd_a, sd_c;
  cv::meanStdDev(lap_a, mean, sd_a);
  cv::meanStdDev(lap_c, mean, sd_c);
  EXPECT_LT(sd_c[0], 0.5 * sd_a[0]);
}

// With every encoder error off, integrating the ticks reproduces the ground-truth motion (up to
// the tick quantisation: 2*pi*0.1 m / 4096 = 0.15 mm per tick).
TEST(SyntheticEncoders, ExactTicksIntegrateToGroundTruth) {
  for (const std::string scenario : {"loop", "lab-wall", "straight"}) {
    SyntheticOptions o = datasets::ScenarioDefaults(scenario, 1);
    o.tick_noise_sigma = 0;
    o.slip_left = o.slip_right = o.scale_error = 0;
    o.slip_event_rate_hz = 0;
    datasets::ScenarioPlan plan = datasets::BuildScenario(o);
    for (datasets::MotionSegment& s : plan.segments) {  // lab-wall's scripted errors too
      s.encoder_scale = 1.0;
      s.encoder_extra_dtheta_rad = 0.0;
      s.encoder_wiggle_rad = 0.0;
      s.lateral_m_per_s = 0.0;
    }
    const auto samples = datasets::SimulateEncoders(plan, o, plan.frame_t_ns.back());
    const RobotModel robot = datasets::SyntheticRobot(o);
    Eigen::Isometry3d world_from_robot = datasets::PlanPoseAt(plan, 0);
    WheelOdometrySample last = samples.front();
    size_t next = 1;
    for (int64_t t : plan.frame_t_ns) {
      std::vector<WheelOdometrySample> window;
      while (next < samples.size() && samples[next].t_ns <= t) window.push_back(samples[next++]);
      const Eigen::Isometry3d motion = IntegrateOdometry(robot, last, window);
      if (!window.empty()) last = window.back();
      world_from_robot = world_from_robot * motion;
      const Eigen::Isometry3d gt = datasets::PlanPoseAt(plan, t);
      EXPECT_LT((world_from_robot.translation() - gt.translation()).norm(), 2e-3)
          << scenario << " t=" << t;
      double x, y, th, gx, gy, gth;
      PlanarFromPose(world_from_robot, &x, &y, &th);
      PlanarFromPose(gt, &gx, &gy, &gth);
      EXPECT_LT(std::abs(std::remainder(th - gth, 2 * M_PI)), 2e-3) << scenario << " t=" << t;
    }
    if (scenario == "loop") {
      // The loop closes: the robot ends where it started.
      EXPECT_LT((datasets::PlanPoseAt(plan, plan.frame_t_ns.back()).translation() -
                 datasets::PlanPoseAt(plan, 0).translation())
                    .norm(),
                1e-6);
    }
  }
}

// The encoder-only track of an experiment: (x, y, heading) after integrating every sample.
void EncoderEnd(const SyntheticOptions& o, double* x, double* y, double* th, double* gx,
                double* gy) {
  const datasets::ScenarioPlan plan = datasets::BuildScenario(o);
  const auto samples = datasets::SimulateEncoders(plan, o, plan.frame_t_ns.back());
  const Eigen::Isometry3d end =
      datasets::PlanPoseAt(plan, 0) *
      IntegrateOdometry(datasets::SyntheticRobot(o), samples.front(),
                        std::vector<WheelOdometrySample>(samples.begin() + 1, samples.end()));
  PlanarFromPose(end, x, y, th);
  const Eigen::Isometry3d gt = datasets::PlanPoseAt(plan, plan.frame_t_ns.back());
  *gx = gt.translation().x();
  *gy = gt.translation().y();
}

TEST(SyntheticScenarios, StraightExperimentsHaveThePapersEncoderFaults) {
  // Kim & Kim, Table 1, Encoder column: the experiments' Max along the travel (mm) and a few mm
  // across; seeds 1-5 are experiments 1-5.
  const double paper_max_m[5] = {0.903, 0.617, 0.652, 1.434, 0.548};
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const SyntheticOptions o = datasets::ScenarioDefaults("straight", seed);
    double x, y, th, gx, gy;
    EncoderEnd(o, &x, &y, &th, &gx, &gy);
    EXPECT_NEAR(gx, 4.0, 1e-9);  // ~4 m straight ahead
    EXPECT_NEAR(gy, 0.0, 1e-9);
    // The encoder track ends the paper's Max ahead (within the counting noise), a few mm across.
    EXPECT_NEAR(x - gx, paper_max_m[seed - 1], 0.01) << "seed " << seed;
    EXPECT_LT(std::abs(y - gy), 0.015) << "seed " << seed;
    EXPECT_LT(std::abs(th), 0.5 * M_PI / 180) << "seed " << seed;
  }
  // Other seeds draw a forward error in the paper's range.
  for (uint64_t seed : {6, 7, 100}) {
    const SyntheticOptions o = datasets::ScenarioDefaults("straight", seed);
    EXPECT_GE(o.scale_error * 4.0, 0.548) << "seed " << seed;
    EXPECT_LE(o.scale_error * 4.0, 1.434) << "seed " << seed;
  }
}

TEST(SyntheticScenarios, LabWallFollowsTheThesisTables) {
  // Without the counting noise, so that the scripted per-step errors can be checked tightly.
  SyntheticOptions o = datasets::ScenarioDefaults("lab-wall", 1);
  o.tick_noise_sigma = 0.0;
  const datasets::ScenarioPlan plan = datasets::BuildScenario(o);
  ASSERT_EQ(plan.frame_t_ns.size(), 5u);
  const auto samples = datasets::SimulateEncoders(plan, o, plan.frame_t_ns.back());
  const RobotModel robot = datasets::SyntheticRobot(o);
  // Thesis Table 1 (true dz, dx in cm) and Table 2 (odometry heading in deg; x to the right and
  // z forward in cm, from its start reading z = 0.1).
  const double true_dz[4] = {100, 99, 99, 102}, true_dx[4] = {0, 6.5, 5.5, 6.0};
  const double odo_heading[4] = {-0.53, -0.84, -1.20, -1.52};
  const double odo_x[4] = {7, 18, 34, 59}, odo_z[4] = {98.4, 196.7, 294.9, 398.3};
  Eigen::Isometry3d odo = Eigen::Isometry3d::Identity();
  WheelOdometrySample last = samples.front();
  size_t next = 1;
  for (int k = 1; k < 5; ++k) {
    const Eigen::Isometry3d a = datasets::PlanPoseAt(plan, plan.frame_t_ns[k - 1]);
    const Eigen::Isometry3d b = datasets::PlanPoseAt(plan, plan.frame_t_ns[k]);
    EXPECT_NEAR((b.translation() - a.translation()).x(), true_dz[k - 1] / 100, 1e-9);
    EXPECT_NEAR((b.translation() - a.translation()).y(), -true_dx[k - 1] / 100, 1e-9);
    std::vector<WheelOdometrySample> window;
    while (next < samples.size() && samples[next].t_ns <= plan.frame_t_ns[k]) {
      window.push_back(samples[next++]);
    }
    const Eigen::Isometry3d step = IntegrateOdometry(robot, last, window);
    last = window.back();
    odo = odo * step;
    double x, y, th;
    PlanarFromPose(odo, &x, &y, &th);
    EXPECT_NEAR(th * 180 / M_PI, odo_heading[k - 1], 0.03) << "location " << k;
    // The odometry's sideways drift (7/18/34/59 cm against the true 0/6.5/12/18) and its
    // forward reading, as the thesis's robot reported them.
    EXPECT_NEAR(-y * 100, odo_x[k - 1], 0.3) << "location " << k;
    EXPECT_NEAR(x * 100, odo_z[k - 1], 0.3) << "location " << k;
  }
  // The thesis's optics and mounting on the fixed rig: 384x288 px, f = 1939.53 * 384 / 752 =
  // 990.4 px, baseline 25.2 cm, 79 cm above the floor.
  const StereoCalibration calib = datasets::SyntheticCalibration(o);
  EXPECT_EQ(calib.rectified.width, 384);
  EXPECT_EQ(calib.rectified.height, 288);
  EXPECT_NEAR(calib.rectified.fx, 990.4, 0.05);
  EXPECT_EQ(calib.rectified.baseline_m, 0.252);
  EXPECT_NEAR(calib.robot_from_cam.translation().z(), 0.79, 1e-12);
  EXPECT_NE(plan.description.find("fixed stereo rig replaces the thesis's active head"),
            std::string::npos)
      << plan.description;
  // The robot starts 721.5 cm from the wall.
  EXPECT_NEAR(plan.world.quads[6].position - datasets::PlanPoseAt(plan, 0).translation().x(),
              7.215 - 0.002, 1e-9);
}

TEST(SyntheticOptionsTest, SetValidateAndList) {
  SyntheticOptions o = datasets::ScenarioDefaults("corridor", 2);
  datasets::SetSyntheticOption("hfov_deg", "75.5", &o);
  EXPECT_EQ(o.hfov_deg, 75.5);
  datasets::SetSyntheticOption("frames", "12", &o);
  EXPECT_EQ(o.frames, 12);
  try {
    datasets::SetSyntheticOption("fov", "60", &o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("hfov_deg"), std::string::npos) << e.what();
  }
  try {
    datasets::SetSyntheticOption("baseline_m", "-0.1", &o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("baseline_m = -0.1, must be in (0, 10]"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(datasets::SetSyntheticOption("width", "12.5", &o), Error);
  EXPECT_THROW(datasets::SetSyntheticOption("width", "abc", &o), Error);
  EXPECT_THROW(datasets::ScenarioDefaults("maze", 1), Error);
  // The listed values round-trip: setting them all again gives the same cache key.
  SyntheticOptions copy = datasets::ScenarioDefaults("straight", 9);
  for (const auto& [k, v] : datasets::SyntheticOptionValues(o)) {
    datasets::SetSyntheticOption(k, v, &copy);
  }
  EXPECT_EQ(datasets::SyntheticCacheKey(copy), datasets::SyntheticCacheKey(o));
  EXPECT_EQ(copy.slip_left, o.slip_left);
}

}  // namespace
}  // namespace stereobench
