// The euroc source plugin on the real V1_01_easy extract and on small constructed sequences.
#include "source_test_support.h"
#include "stereobench/datasets/simulated_encoders.h"
#include "stereobench/kinematics.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

namespace stereobench {
namespace {

using testing_support::DataDir;
using testing_support::InputErrorOf;
using testing_support::MakeSource;
using testing_support::PatternImage;
using testing_support::ReadAll;
using testing_support::RecordingHost;
using testing_support::TempDir;
using testing_support::WritePng;
using testing_support::WriteText;

std::string Mav0() { return DataDir() + "/euroc/V1_01_easy/mav0"; }

// ---- Independent, deliberately simple readers of the EuRoC files. ----

// The numbers between the '[' after `key:` and the matching ']', possibly over several lines.
std::vector<double> YamlList(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("\n" + key + ":");
  if (at == std::string::npos) return {};
  size_t open = text.find('[', at);
  const size_t close = text.find(']', open);
  std::string inner = text.substr(open + 1, close - open - 1);
  std::replace(inner.begin(), inner.end(), ',', ' ');
  std::istringstream s(inner);
  std::vector<double> out;
  double v;
  while (s >> v) out.push_back(v);
  return out;
}

std::vector<std::vector<std::string>> CsvRows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::istringstream s(line);
    std::string f;
    while (std::getline(s, f, ',')) fields.push_back(f);
    rows.push_back(fields);
  }
  return rows;
}

struct HandCamera {
  cv::Matx33d k;
  std::vector<double> d;
  Eigen::Isometry3d body_from_cam = Eigen::Isometry3d::Identity();
};

HandCamera ReadHandCamera(const std::string& yaml) {
  HandCamera c;
  const std::vector<double> k = YamlList(yaml, "intrinsics");
  c.k = cv::Matx33d(k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1);
  c.d = YamlList(yaml, "distortion_coefficients");
  const std::vector<double> t = YamlList(yaml, "  data");
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = t[i];
  c.body_from_cam.matrix() = m;
  return c;
}

Eigen::Isometry3d HandRobotFromCam() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return t;
}

struct HandRectification {
  cv::Mat r1, r2, p1, p2;
};

HandRectification Rectify(const HandCamera& c0, const HandCamera& c1, cv::Size size) {
  const Eigen::Isometry3d cam1_from_cam0 = c1.body_from_cam.inverse() * c0.body_from_cam;
  cv::Matx33d r;
  cv::Vec3d t;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = cam1_from_cam0.linear()(i, j);
    t[i] = cam1_from_cam0.translation()(i);
  }
  HandRectification h;
  cv::Mat q;
  cv::stereoRectify(c0.k, c0.d, c1.k, c1.d, size, r, t, h.r1, h.r2, h.p1, h.p2, q,
                    cv::CALIB_ZERO_DISPARITY, 0.0, size);
  return h;
}

Eigen::Isometry3d BodyFromRobot(const HandCamera& c0, const HandRectification& h) {
  Eigen::Isometry3d cam0_from_rect = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) cam0_from_rect.linear()(i, j) = h.r1.at<double>(j, i);
  }
  return c0.body_from_cam * cam0_from_rect * HandRobotFromCam().inverse();
}

// ---- Real data ----

TEST(EurocReal, PairsFramesAndGroundTruthCoverage) {
  SB_REQUIRE_DATA_PATH(Mav0());
  auto source = MakeSource("euroc", ParamValues{}, DefaultHostServices());
  source->Open(Mav0());
  // Expected counts from the files: pairs are the timestamps in both data.csv files (cam1 lists 4
  // rows after cam0's last, whose images are not in the extract); covered frames lie inside the
  // ground truth's first and last timestamps.
  const auto cam0 = CsvRows(Mav0() + "/cam0/data.csv");
  const auto cam1 = CsvRows(Mav0() + "/cam1/data.csv");
  const auto gt = CsvRows(Mav0() + "/state_groundtruth_estimate0/data.csv");
  std::set<int64_t> cam1_t;
  for (const auto& r : cam1) cam1_t.insert(std::stoll(r[0]));
  std::vector<int64_t> paired;
  for (const auto& r : cam0) {
    if (cam1_t.count(std::stoll(r[0]))) paired.push_back(std::stoll(r[0]));
  }
  const int64_t gt_first = std::stoll(gt.front()[0]), gt_last = std::stoll(gt.back()[0]);
  const auto covered = std::count_if(paired.begin(), paired.end(),
                                     [&](int64_t t) { return t >= gt_first && t <= gt_last; });
  ASSERT_EQ(paired.size(), 95u);  // README: 95 stereo pairs, 74 inside the ground truth
  ASSERT_EQ(covered, 74);

  const SequenceInfo& info = source->Info();
  EXPECT_EQ(info.name, "euroc-V1_01_easy");
  EXPECT_EQ(info.num_frames, 95);
  EXPECT_TRUE(info.has_groundtruth);
  EXPECT_EQ(info.metadata.at("frames_without_groundtruth"), "21");
  EXPECT_EQ(info.metadata.at("unpaired_rows"), std::to_string(cam1.size() - paired.size()));
  const std::vector<SourceFrame> frames = ReadAll(source.get());
  ASSERT_EQ(frames.size(), 95u);
  int with_gt = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].frame.t_ns, paired[i]);
    EXPECT_EQ(frames[i].frame.left.cols, 752);  // alpha 0 keeps the raw size
    EXPECT_EQ(frames[i].frame.left.rows, 480);
    EXPECT_EQ(frames[i].frame.left.type(), CV_8UC1);
    EXPECT_EQ(frames[i].frame.right.size(), frames[i].frame.left.size());
    const bool inside = paired[i] >= gt_first && paired[i] <= gt_last;
    EXPECT_EQ(frames[i].world_from_robot_gt.has_value(), inside) << i;
    with_gt += inside;
    // Simulated encoder samples exist only where the ground truth does.
    EXPECT_EQ(frames[i].odometry.size(), inside ? 1u : 0u) << i;
  }
  EXPECT_EQ(with_gt, 74);
  EXPECT_TRUE(frames[21].world_from_robot_gt->isApprox(Eigen::Isometry3d::Identity(), 1e-12));
  EXPECT_FALSE(frames[20].world_from_robot_gt.has_value());
  EXPECT_TRUE(info.odometry_simulated);
  EXPECT_NE(info.odometry_note.find("simulated from ground truth"), std::string::npos);
}

TEST(EurocReal, CalibrationMatchesSensorYaml) {
  SB_REQUIRE_DATA_PATH(Mav0());
  auto source = MakeSource("euroc", ParamValues{}, DefaultHostServices());
  source->Open(Mav0());
  const StereoCalibration& calib = source->Info().calibration;
  ASSERT_TRUE(calib.raw.has_value());
  const HandCamera c0 = ReadHandCamera(Mav0() + "/cam0/sensor.yaml");
  const HandCamera c1 = ReadHandCamera(Mav0() + "/cam1/sensor.yaml");
  EXPECT_DOUBLE_EQ(calib.raw->left.K(0, 0), 458.654);   // fu of cam0/sensor.yaml
  EXPECT_DOUBLE_EQ(calib.raw->right.K(1, 2), 255.238);  // cv of cam1/sensor.yaml
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_DOUBLE_EQ(calib.raw->left.K(i, j), c0.k(i, j));
      EXPECT_DOUBLE_EQ(calib.raw->right.K(i, j), c1.k(i, j));
    }
  }
  EXPECT_EQ(calib.raw->left.D, c0.d);
  EXPECT_EQ(calib.raw->right.D, c1.d);
  EXPECT_EQ(calib.raw->left.width, 752);
  EXPECT_EQ(calib.raw->left.height, 480);
  // R, T: cam1_from_cam0 from the two T_BS; the baseline is the distance of the camera centres.
  const Eigen::Isometry3d cam1_from_cam0 = c1.body_from_cam.inverse() * c0.body_from_cam;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(calib.raw->T[i], cam1_from_cam0.translation()(i), 1e-9);
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(calib.raw->R(i, j), cam1_from_cam0.linear()(i, j), 1e-6);
  }
  const HandRectification h = Rectify(c0, c1, cv::Size(752, 480));
  const PinholeStereo& rect = calib.rectified;
  EXPECT_NEAR(rect.fx, h.p1.at<double>(0, 0), 1e-9);
  EXPECT_NEAR(rect.fy, h.p1.at<double>(1, 1), 1e-9);
  EXPECT_NEAR(rect.cx, h.p1.at<double>(0, 2), 1e-9);
  EXPECT_NEAR(rect.cy, h.p1.at<double>(1, 2), 1e-9);
  EXPECT_NEAR(rect.baseline_m,
              (c1.body_from_cam.translation() - c0.body_from_cam.translation()).norm(), 1e-6);
  EXPECT_NEAR(rect.baseline_m, 0.110, 0.002);  // the VI-sensor's 11 cm baseline
  EXPECT_EQ(rect.width, 752);
  EXPECT_EQ(rect.height, 480);
  EXPECT_TRUE(calib.robot_from_cam.isApprox(HandRobotFromCam(), 1e-12));
}

TEST(EurocReal, ImagesAreRectifiedWithTheFileCalibration) {
  SB_REQUIRE_DATA_PATH(Mav0());
  auto source = MakeSource("euroc", ParamValues{}, DefaultHostServices());
  source->Open(Mav0());
  SourceFrame frame;
  ASSERT_TRUE(source->Next(&frame));
  const HandCamera c0 = ReadHandCamera(Mav0() + "/cam0/sensor.yaml");
  const HandCamera c1 = ReadHandCamera(Mav0() + "/cam1/sensor.yaml");
  const cv::Size size(752, 480);
  const HandRectification h = Rectify(c0, c1, size);
  const auto rows0 = CsvRows(Mav0() + "/cam0/data.csv");
  const auto rows1 = CsvRows(Mav0() + "/cam1/data.csv");
  const cv::Mat raw[2] = {cv::imread(Mav0() + "/cam0/data/" + rows0[0][1], cv::IMREAD_GRAYSCALE),
                          cv::imread(Mav0() + "/cam1/data/" + rows1[0][1], cv::IMREAD_GRAYSCALE)};
  const cv::Mat* got[2] = {&frame.frame.left, &frame.frame.right};
  for (int cam = 0; cam < 2; ++cam) {
    // Float maps here, fixed-point maps in the plugin: they differ by interpolation rounding.
    cv::Mat mx, my, expected;
    cv::initUndistortRectifyMap(cam == 0 ? c0.k : c1.k, cam == 0 ? c0.d : c1.d,
                                cam == 0 ? h.r1 : h.r2, cam == 0 ? h.p1 : h.p2, size, CV_32FC1, mx,
                                my);
    cv::remap(raw[cam], expected, mx, my, cv::INTER_LINEAR);
    cv::Mat diff;
    cv::absdiff(*got[cam], expected, diff);
    EXPECT_LT(cv::mean(diff)[0], 1.0) << "camera " << cam;
    // And rectification did something: the raw image is far from the rectified one.
    cv::absdiff(*got[cam], raw[cam], diff);
    EXPECT_GT(cv::mean(diff)[0], 5.0) << "camera " << cam;
  }
}

TEST(EurocReal, GroundTruthInterpolatedForTheRectifiedCamera) {
  SB_REQUIRE_DATA_PATH(Mav0());
  auto source = MakeSource("euroc", ParamValues{}, DefaultHostServices());
  source->Open(Mav0());
  const std::vector<SourceFrame> frames = ReadAll(source.get());
  const auto gt = CsvRows(Mav0() + "/state_groundtruth_estimate0/data.csv");
  std::vector<int64_t> gt_t;
  for (const auto& r : gt) gt_t.push_back(std::stoll(r[0]));

  // world_from_body at t by hand: the row at t when one is within 1 us of it (the source keeps the
  // official rows, so that groundtruth.tum compares with the CSV as it is), else lerp of the
  // position and slerp of the quaternion (w first).
  auto row_near = [&](int64_t t) -> std::optional<size_t> {
    const size_t i = std::lower_bound(gt_t.begin(), gt_t.end(), t - 1000) - gt_t.begin();
    if (i < gt_t.size() && std::llabs(gt_t[i] - t) <= 1000) return i;
    return std::nullopt;
  };
  auto world_from_body = [&](int64_t t) {
    const size_t hi = std::lower_bound(gt_t.begin(), gt_t.end(), t) - gt_t.begin();
    size_t lo = gt_t[hi] == t ? hi : hi - 1;
    double s = hi == lo ? 0.0 : double(t - gt_t[lo]) / double(gt_t[hi] - gt_t[lo]);
    if (const std::optional<size_t> row = row_near(t)) {
      lo = *row;
      s = 0.0;
    }
    auto pose = [&](size_t i, Eigen::Vector3d* p, Eigen::Quaterniond* q) {
      *p = Eigen::Vector3d(std::stod(gt[i][1]), std::stod(gt[i][2]), std::stod(gt[i][3]));
      *q = Eigen::Quaterniond(std::stod(gt[i][4]), std::stod(gt[i][5]), std::stod(gt[i][6]),
                              std::stod(gt[i][7]))
               .normalized();
    };
    Eigen::Vector3d p0, p1;
    Eigen::Quaterniond q0, q1;
    pose(lo, &p0, &q0);
    pose(hi, &p1, &q1);
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = q0.slerp(s, q1).toRotationMatrix();
    out.translation() = p0 + s * (p1 - p0);
    return out;
  };
  const HandCamera c0 = ReadHandCamera(Mav0() + "/cam0/sensor.yaml");
  const HandCamera c1 = ReadHandCamera(Mav0() + "/cam1/sensor.yaml");
  const Eigen::Isometry3d body_from_robot = BodyFromRobot(c0, Rectify(c0, c1, cv::Size(752, 480)));
  const size_t first = 21;  // the first frame inside the ground truth (see the test above)
  ASSERT_TRUE(frames[first].world_from_robot_gt.has_value());
  const Eigen::Isometry3d robot0_from_world =
      (world_from_body(frames[first].frame.t_ns) * body_from_robot).inverse();
  // A frame whose time is 256 ns off its ground-truth row (frames 25, 29, ... in this extract: the
  // camera and motion-capture stamps disagree by that much): it takes the row, not an
  // interpolation 5e-5 of the way to the next one.
  size_t k = 0;
  for (size_t i = first; i < frames.size() && k == 0; ++i) {
    if (!std::binary_search(gt_t.begin(), gt_t.end(), frames[i].frame.t_ns)) k = i;
  }
  ASSERT_GT(k, first);
  ASSERT_TRUE(row_near(frames[k].frame.t_ns).has_value());
  for (size_t i : {k, frames.size() - 1}) {
    const Eigen::Isometry3d expected =
        robot0_from_world * world_from_body(frames[i].frame.t_ns) * body_from_robot;
    ASSERT_TRUE(frames[i].world_from_robot_gt.has_value()) << i;
    const Eigen::Isometry3d& got = *frames[i].world_from_robot_gt;
    EXPECT_NEAR((got.translation() - expected.translation()).norm(), 0.0, 1e-9) << i;
    EXPECT_TRUE(got.linear().isApprox(expected.linear(), 1e-9)) << i;
  }
  // README: the MAV has not taken off, it moves about 2 cm over the covered frames: this extract
  // tests loading, rectification and frames, never motion accuracy.
  EXPECT_LT(frames.back().world_from_robot_gt->translation().norm(), 0.1);
}

// ---- Constructed sequences ----

// cam0 at the body origin, cam1 10 cm to its right (+x of the camera), identical ideal cameras.
std::string SensorYaml(double fx, double tx, const std::string& extra_intrinsics = "") {
  std::ostringstream s;
  s << "%YAML:1.0\n"
       "sensor_type: camera\n"
       "T_BS:\n"
       "  cols: 4\n"
       "  rows: 4\n"
       "  data: [1.0, 0.0, 0.0, "
    << tx
    << ",\n"
       "         0.0, 1.0, 0.0, 0.0,\n"
       "         0.0, 0.0, 1.0, 0.0,\n"
       "         0.0, 0.0, 0.0, 1.0]\n"
       "rate_hz: 20\n"
       "resolution: [32, 24]\n"
       "camera_model: pinhole\n"
       "intrinsics: ["
    << fx << ", " << fx << ", 16, 12" << extra_intrinsics
    << "] #fu, fv, cu, cv\n"
       "distortion_model: radial-tangential\n"
       "distortion_coefficients: [0.0, 0.0, 0.0, 0.0]\n";
  return s.str();
}

class EurocConstructed : public ::testing::Test {
 protected:
  void SetUp() override {
    mav0_ = tmp_.path() + "/seq/mav0";
    std::string csv = "#timestamp [ns],filename\n";
    for (int i = 0; i < 4; ++i) {
      const std::string name = std::to_string(Time(i)) + ".png";
      csv += std::to_string(Time(i)) + "," + name + "\n";
      WritePng(mav0_ + "/cam0/data/" + name, PatternImage(32, 24, i));
      WritePng(mav0_ + "/cam1/data/" + name, PatternImage(32, 24, i + 10));
    }
    WriteText(mav0_ + "/cam0/data.csv", csv);
    WriteText(mav0_ + "/cam1/data.csv", csv);
    WriteText(mav0_ + "/cam0/sensor.yaml", SensorYaml(40, 0.0));
    WriteText(mav0_ + "/cam1/sensor.yaml", SensorYaml(40, 0.1));
    // Ground truth from frame 1's time to after frame 3's, every 20 ms (frames are 50 ms apart,
    // so frames 2 and 3 fall between samples): the body moves at 1 m/s along its z axis (the
    // camera's optical axis, i.e. robot forward) and turns at 1 rad/s about its -y axis (camera
    // down, i.e. robot up).
    std::string gt =
        "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x "
        "[], q_RS_y [], q_RS_z []\n";
    for (int j = 0; j <= 10; ++j) {
      const int64_t t = Time(1) + j * 20000000;
      const double s = 1e-9 * (t - Time(1));
      const Eigen::Quaterniond q(Eigen::AngleAxisd(s, -Eigen::Vector3d::UnitY()));
      char row[256];
      std::snprintf(row, sizeof(row), "%lld,%.12f,%.12f,%.12f,%.15f,%.15f,%.15f,%.15f\n",
                    static_cast<long long>(t), 0.0, 0.0, s, q.w(), q.x(), q.y(), q.z());
      gt += row;
    }
    WriteText(mav0_ + "/state_groundtruth_estimate0/data.csv", gt);
  }
  static int64_t Time(int i) { return 1000000000LL + i * 50000000LL; }

  PluginInstance<Source> Open(ParamValues params = {}) {
    auto source = MakeSource("euroc", params, host_.services);
    source->Open(mav0_);
    return source;
  }
  ParamValues Skip() {
    ParamValues p;
    p.Set("on_error", std::string("skip"));
    return p;
  }

  TempDir tmp_;
  std::string mav0_;
  RecordingHost host_;
};

TEST_F(EurocConstructed, IdealPairAndInterpolatedGroundTruth) {
  ParamValues p;
  p.Set("encoder_noise_per_m", 0.0);
  p.Set("encoder_faults", std::string("none"));  // exact ticks
  p.Set("ticks_per_rev", int64_t{1000000});
  auto source = Open(p);
  const SequenceInfo& info = source->Info();
  EXPECT_EQ(info.name, "euroc-seq");
  EXPECT_NEAR(info.calibration.rectified.fx, 40.0, 1e-9);  // no distortion, no rotation
  EXPECT_NEAR(info.calibration.rectified.baseline_m, 0.1, 1e-12);
  EXPECT_EQ(info.metadata.at("frames_without_groundtruth"), "1");
  const auto frames = ReadAll(source.get());
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_FALSE(frames[0].world_from_robot_gt.has_value());
  // Undistorted, unrotated: the rectified image is the raw one.
  EXPECT_EQ(cv::norm(frames[2].frame.left, PatternImage(32, 24, 2), cv::NORM_INF), 0.0);
  // Robot frame = the camera's (x forward = camera z, z up = camera -y): after dt seconds the
  // robot is dt m forward and turned by dt rad to the left (counter-clockwise from above).
  for (int i = 1; i < 4; ++i) {
    const double dt = 1e-9 * (Time(i) - Time(1));
    ASSERT_TRUE(frames[i].world_from_robot_gt.has_value());
    const Eigen::Isometry3d& got = *frames[i].world_from_robot_gt;
    EXPECT_NEAR((got.translation() - Eigen::Vector3d(dt, 0, 0)).norm(), 0.0, 1e-9)
        << got.translation().transpose();
    double x, y, theta;
    PlanarFromPose(got, &x, &y, &theta);
    EXPECT_NEAR(theta, dt, 1e-9) << i;
  }
  // Encoders: one sample per covered frame, and zero-noise ticks integrate back to the motion.
  EXPECT_TRUE(frames[0].odometry.empty());
  ASSERT_EQ(frames[1].odometry.size(), 1u);
  const Eigen::Isometry3d motion = IntegrateOdometry(
      *info.robot, frames[1].odometry[0], {frames[2].odometry[0], frames[3].odometry[0]});
  double x, y, theta;
  PlanarFromPose(motion, &x, &y, &theta);
  EXPECT_NEAR(theta, 0.1, 1e-5);
}

TEST_F(EurocConstructed, EncoderRate) {
  ParamValues p;
  p.Set("encoder_rate_hz", 100.0);
  auto source = Open(p);
  const auto frames = ReadAll(source.get());
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(cv::norm(frames[3].frame.right, PatternImage(32, 24, 13), cv::NORM_INF), 0.0);
  // Ground truth from frame 1 on; 100 Hz samples from frame 1's time: 1, then 5 per 50 ms frame.
  EXPECT_TRUE(frames[0].odometry.empty());
  ASSERT_EQ(frames[1].odometry.size(), 1u);
  for (size_t i = 2; i < frames.size(); ++i) {
    ASSERT_EQ(frames[i].odometry.size(), 5u) << i;
    EXPECT_GT(frames[i].odometry.front().t_ns, frames[i - 1].frame.t_ns);
    EXPECT_EQ(frames[i].odometry.back().t_ns, frames[i].frame.t_ns);
  }
}

TEST_F(EurocConstructed, TrailingUnpairedRowsAreLeftOut) {
  std::ofstream(mav0_ + "/cam1/data.csv", std::ios::app)
      << std::to_string(Time(4)) << "," << Time(4) << ".png\n";
  auto source = Open();
  EXPECT_EQ(source->Info().num_frames, 4);
  EXPECT_EQ(source->Info().metadata.at("unpaired_rows"), "1");
}

TEST_F(EurocConstructed, MismatchedTimestampNamesFileAndLine) {
  WriteText(mav0_ + "/cam1/data.csv", "#timestamp [ns],filename\n" + std::to_string(Time(0)) +
                                          ",a.png\n" + std::to_string(Time(1) + 1) + ",b.png\n" +
                                          std::to_string(Time(2)) + ",c.png\n" +
                                          std::to_string(Time(3)) + ",d.png\n");
  for (const char* n : {"a", "b", "c", "d"}) {
    WritePng(mav0_ + "/cam1/data/" + n + ".png", PatternImage(32, 24, 0));
  }
  const std::string message = InputErrorOf([&] { Open(); });
  EXPECT_NE(message.find("cam0/data.csv:3: timestamp " + std::to_string(Time(1)) +
                         " has no identical timestamp in"),
            std::string::npos)
      << message;
  // Skipping drops both unmatched rows.
  auto source = Open(Skip());
  EXPECT_EQ(source->Info().num_frames, 3);
  EXPECT_EQ(source->Skipped().size(), 2u);
  EXPECT_TRUE(host_.logger.Contains(LogLevel::kWarning, "cam1/data.csv:3"));
}

TEST_F(EurocConstructed, CsvErrors) {
  struct Case {
    std::string row;  // replaces the second data row of cam0/data.csv
    std::string expected;
  };
  const Case cases[] = {
      {std::to_string(Time(1)) + ",x.png,extra", "cam0/data.csv:3: expected 2 columns"},
      {"12ab," + std::to_string(Time(1)) + ".png",
       "cam0/data.csv:3: column 1 (timestamp [ns]): expected an integer, got '12ab'"},
      {std::to_string(Time(0)) + "," + std::to_string(Time(0)) + ".png",
       "cam0/data.csv:3: timestamp " + std::to_string(Time(0)) + " repeats the previous row's"},
      {std::to_string(Time(0) - 1) + ",z.png", "cam0/data.csv:3: timestamp " +
                                                   std::to_string(Time(0) - 1) +
                                                   " is before the previous row's"},
  };
  for (const Case& c : cases) {
    std::string csv = "#timestamp [ns],filename\n" + std::to_string(Time(0)) + "," +
                      std::to_string(Time(0)) + ".png\n" + c.row + "\n";
    for (int i = 2; i < 4; ++i)
      csv += std::to_string(Time(i)) + "," + std::to_string(Time(i)) + ".png\n";
    WriteText(mav0_ + "/cam0/data.csv", csv);
    const std::string message = InputErrorOf([&] { Open(); });
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.row << " -> " << message;
  }
  WriteText(mav0_ + "/cam0/data.csv", "#timestamp [ns],filename\n");
  const std::string message = InputErrorOf([&] { Open(Skip()); });
  EXPECT_NE(message.find("no stereo pairs (empty sequence"), std::string::npos) << message;
}

TEST_F(EurocConstructed, MissingListedImage) {
  std::filesystem::remove(mav0_ + "/cam1/data/" + std::to_string(Time(2)) + ".png");
  const std::string message = InputErrorOf([&] { Open(); });
  EXPECT_NE(message.find("cam1/data.csv:4: image file"), std::string::npos) << message;
  EXPECT_NE(message.find("is missing"), std::string::npos) << message;
  auto source = Open(Skip());
  EXPECT_EQ(ReadAll(source.get()).size(), 3u);
  EXPECT_EQ(source->Skipped().size(), 1u);
}

TEST_F(EurocConstructed, BadImagesAtNext) {
  WriteText(mav0_ + "/cam0/data/" + std::to_string(Time(1)) + ".png", "garbage");
  WritePng(mav0_ + "/cam1/data/" + std::to_string(Time(2)) + ".png", PatternImage(31, 24, 0));
  {
    auto source = Open();
    SourceFrame frame;
    ASSERT_TRUE(source->Next(&frame));
    const std::string message = InputErrorOf([&] { source->Next(&frame); });
    EXPECT_NE(message.find(std::to_string(Time(1)) + ".png: cannot read or decode"),
              std::string::npos)
        << message;
    const std::string size_message = InputErrorOf([&] { source->Next(&frame); });
    EXPECT_NE(size_message.find(".png: size 31x24, expected 32x24 (resolution in "
                                "cam1/sensor.yaml)"),
              std::string::npos)
        << size_message;
  }
  auto source = Open(Skip());
  const auto frames = ReadAll(source.get());
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].frame.t_ns, Time(3));
  EXPECT_EQ(source->Skipped().size(), 2u);
}

TEST_F(EurocConstructed, SensorYamlErrors) {
  struct Case {
    std::string yaml;
    std::string expected;
  };
  std::string no_intrinsics = SensorYaml(40, 0.1);
  no_intrinsics.erase(no_intrinsics.find("intrinsics:"),
                      no_intrinsics.find('\n', no_intrinsics.find("intrinsics:")) + 1 -
                          no_intrinsics.find("intrinsics:"));
  std::string no_tbs = SensorYaml(40, 0.1);
  no_tbs.replace(no_tbs.find("T_BS:"), 5, "T_XX:");
  std::string bad_number = SensorYaml(40, 0.1);
  bad_number.replace(bad_number.find("0.0, 1.0, 0.0, 0.0"), 3, "abc");
  const Case cases[] = {
      {no_intrinsics, "cam1/sensor.yaml: missing key 'intrinsics'"},
      {no_tbs, "cam1/sensor.yaml: missing key 'T_BS'"},
      {SensorYaml(0, 0.1), "cam1/sensor.yaml:13: intrinsics: focal lengths fu = 0"},
      {SensorYaml(-5, 0.1), "cam1/sensor.yaml:13: intrinsics: focal lengths fu = -5"},
      {SensorYaml(40, 0.1, ", 7"),
       "cam1/sensor.yaml:13: intrinsics: expected [fu, fv, cu, cv], "
       "got 5 values"},
      {bad_number, "cam1/sensor.yaml:7: T_BS.data: expected a number, got 'abc'"},
      // cam1 to the left of cam0: a negative baseline.
      {SensorYaml(40, -0.1), "cam1/sensor.yaml: T_BS: the rectified pair has"},
      // Found by tests/fuzz/euroc_source_fuzz: both cameras at one place made cv::stereoRectify
      // assert (nt > 0) and its cv::Exception escape Open.
      {SensorYaml(40, 0.0), "cam1/sensor.yaml: T_BS: cam1 is 0.000000 m from cam0"},
      {"%YAML:1.0\nT_BS: [1, 2\n", "cam1/sensor.yaml:3: not valid YAML"},
  };
  for (const Case& c : cases) {
    WriteText(mav0_ + "/cam1/sensor.yaml", c.yaml);
    const std::string message = InputErrorOf([&] { Open(Skip()); });  // never skippable
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.expected << " -> " << message;
  }
  std::filesystem::remove(mav0_ + "/cam1/sensor.yaml");
  const std::string message = InputErrorOf([&] { Open(); });
  EXPECT_NE(message.find("cam1/sensor.yaml: cannot open"), std::string::npos) << message;
}

// Found by tests/fuzz/euroc_source_fuzz: a T_BS that is a scalar or a list made yaml-cpp throw
// its own exception (BadSubscript, without the file) out of Open.
TEST_F(EurocConstructed, SensorYamlTbsNotAMappingNamesFileAndLine) {
  for (const char* tbs : {"T_BS: 5\n", "T_BS: [1, 2]\n"}) {
    std::string yaml = SensorYaml(40, 0.1);
    const size_t begin = yaml.find("T_BS:");
    yaml.replace(begin, yaml.find("rate_hz") - begin, tbs);
    WriteText(mav0_ + "/cam1/sensor.yaml", yaml);
    const std::string message = InputErrorOf([&] { Open(); });
    EXPECT_NE(message.find("cam1/sensor.yaml:3: expected a mapping holding 'data'"),
              std::string::npos)
        << message;
  }
}

TEST_F(EurocConstructed, GroundTruthErrors) {
  const std::string path = mav0_ + "/state_groundtruth_estimate0/data.csv";
  const std::string header = "#timestamp,px,py,pz,qw,qx,qy,qz\n";
  const std::string ok_row = std::to_string(Time(1)) + ",0,0,0,1,0,0,0\n";
  struct Case {
    std::string text;
    std::string expected;
  };
  const Case cases[] = {
      {header + ok_row + std::to_string(Time(2)) + ",0,0,0,1,0,0\n",
       "data.csv:3: expected at least 8 columns"},
      {header + ok_row + std::to_string(Time(2)) + ",0,0,0,1,0,0,0,9\n",
       "data.csv:3: expected 8 columns (the same columns as the first row), got 9"},
      {header + ok_row + std::to_string(Time(2)) + ",0,0,nan-ish,1,0,0,0\n",
       "data.csv:3: column 4 (p_RS_R_z [m]): expected a number"},
      {header + ok_row + ok_row, "data.csv:3: timestamp " + std::to_string(Time(1)) + " repeats"},
      {header + ok_row + std::to_string(Time(2)) + ",0,0,0,2,0,0,0\n",
       "data.csv:3: quaternion (w x y z) has norm 2"},
  };
  for (const Case& c : cases) {
    WriteText(path, c.text);
    const std::string message = InputErrorOf([&] { Open(); });
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.expected << " -> " << message;
  }
  // Without a ground-truth file the sequence loads without gt and without encoders.
  std::filesystem::remove(path);
  auto source = Open();
  EXPECT_FALSE(source->Info().has_groundtruth);
  EXPECT_FALSE(source->Info().robot.has_value());
  EXPECT_TRUE(host_.logger.Contains(LogLevel::kWarning, "no encoders can be simulated"));
}

}  // namespace
}  // namespace stereobench
