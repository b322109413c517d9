// `stereobench dataset import` and `dataset export`, end to end through the built binary: a run on
// an imported folder gives the trajectory files of a run on the original spec (synthetic, the
// KITTI clip, the EuRoC clip, a bag written by python3-rosbag), for a vision-only and a fused
// pipeline; an export read back by our own source plugin gives the native original's trajectory;
// the exported bag is read by ROS's own reader (python3-rosbag).
#include "stereobench/datasets/native_format.h"
#include "stereobench/error.h"
#include "tests/common/run_command.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;
using test::RunCommand;

std::string BuildDir() {
  const char* env = std::getenv("STEREOBENCH_BUILD_DIR");
  return env != nullptr && env[0] != '\0' ? env : STEREOBENCH_TEST_BUILD_DIR;
}
std::string SourceDir() { return STEREOBENCH_TEST_SOURCE_DIR; }
std::string Stereobench() { return BuildDir() + "/bin/stereobench"; }
std::string DataDir() {
  const char* env = std::getenv("STEREOBENCH_DATA");
  return env != nullptr && env[0] != '\0' ? env : SourceDir() + "/../shared/data";
}
std::string KittiDir() { return DataDir() + "/kitti-odometry/sequences/06"; }
std::string EurocDir() { return DataDir() + "/euroc/V1_01_easy/mav0"; }

bool RequireData() {
  const char* env = std::getenv("STEREOBENCH_REQUIRE_DATA");
  return env != nullptr && std::string(env) == "1";
}

#define SKIP_WITHOUT(path)                                        \
  do {                                                            \
    if (!fs::exists(path)) {                                      \
      if (RequireData()) FAIL() << "real data missing: " << path; \
      GTEST_SKIP() << "real data missing: " << path;              \
    }                                                             \
  } while (0)

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::vector<double>> Numbers(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::vector<double> row;
    double v;
    while (l >> v) row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

// Largest difference between two trajectory files of the same shape (pose by pose, number by
// number); +inf when the shapes differ.
double MaxDifference(const std::string& a, const std::string& b) {
  const auto x = Numbers(a), y = Numbers(b);
  if (x.size() != y.size() || x.empty()) return INFINITY;
  double d = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (x[i].size() != y[i].size()) return INFINITY;
    for (size_t k = 0; k < x[i].size(); ++k) d = std::max(d, std::abs(x[i][k] - y[i][k]));
  }
  return d;
}

class DatasetConvertTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ =
        (fs::temp_directory_path() / ("sb-convert-test-" + std::to_string(::getpid()))).string();
    fs::remove_all(root_);
    fs::create_directories(root_);
    native_ = root_ + "/native";
    const auto r = RunCommand(Stereobench() + " dataset synth --scenario straight --seed 1 --out " +
                              native_ + " --frames 16 --width 320 --height 240");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // The same sequence without wheel odometry: what KITTI and EuRoC can hold (a pipeline takes
    // the ticks as its motion prior, so the original to compare with must not have them).
    vision_ = root_ + "/vision";
    fs::copy(native_, vision_, fs::copy_options::recursive);
    fs::remove(vision_ + "/odometry.csv");
    fs::remove(vision_ + "/robot.yaml");
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static test::CommandResult Stereo(const std::string& args) {
    return RunCommand(Stereobench() + " " + args);
  }

  // `dataset import SPEC --out root_/NAME`; returns the folder.
  static std::string Import(const std::string& name, const std::string& spec,
                            const std::string& extra = "") {
    const std::string out = root_ + "/" + name;
    const auto r = Stereo("dataset import '" + spec + "' --out " + out + " " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }

  // `dataset export native:DIR --format F --out root_/NAME`; returns the read-back spec it prints.
  static std::string Export(const std::string& name, const std::string& native,
                            const std::string& format, std::string* output = nullptr) {
    const std::string out = root_ + "/" + name;
    const auto r =
        Stereo("dataset export native:" + native + " --format " + format + " --out " + out);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    if (output) *output = r.output;
    const std::string marker = "read back with --dataset '";
    const size_t at = r.output.find(marker);
    if (at == std::string::npos) return "";
    const size_t start = at + marker.size();
    return r.output.substr(start, r.output.find('\'', start) - start);
  }

  // Runs `pipeline` on `spec` into root_/runs/NAME; returns the folder.
  static std::string Run(const std::string& name, const std::string& spec,
                         const std::string& pipeline, const std::string& extra = "") {
    const std::string out = root_ + "/runs/" + name;
    fs::remove_all(out);
    const auto r = Stereo("run " + SourceDir() + "/pipelines/" + pipeline + " --dataset '" + spec +
                          "' --out " + out + " " + extra);
    EXPECT_EQ(r.exit_code, 0) << spec << ":\n" << r.output;
    return out;
  }

  // Every trajectory file of two runs byte-identical.
  static void ExpectSameTrajectoryFiles(const std::string& a, const std::string& b,
                                        bool groundtruth) {
    std::vector<std::string> files = {"trajectory.tum", "trajectory.kitti", "trajectory_robot.tum"};
    if (groundtruth) {
      files.insert(files.end(), {"groundtruth.tum", "groundtruth.kitti", "groundtruth_robot.tum"});
    }
    for (const std::string& f : files) {
      const std::string x = ReadFile(a + "/" + f);
      EXPECT_FALSE(x.empty()) << a << "/" << f;
      EXPECT_EQ(x, ReadFile(b + "/" + f)) << f << " of " << a << " and " << b;
    }
  }

  static std::string root_, native_, vision_;
};
std::string DatasetConvertTest::root_, DatasetConvertTest::native_, DatasetConvertTest::vision_;

// ---------------------------------------------------------------------------------------------
// Import: same trajectory files as on the original spec.

TEST_F(DatasetConvertTest, ImportSyntheticGivesTheSameTrajectoryFiles) {
  const std::string spec = "synthetic:straight?seed=1";
  const std::string dir = Import("imp-synthetic", spec, "--frames 40");
  const std::string meta = ReadFile(dir + "/metadata.yaml");
  EXPECT_NE(meta.find("source_spec: \"synthetic:straight?seed=1\""), std::string::npos) << meta;
  EXPECT_NE(meta.find("odometry_simulated: \"true\""), std::string::npos) << meta;
  EXPECT_FALSE(fs::exists(dir + "/INCOMPLETE"));
  // Ticks only: the files of a ticks sequence, no odometry_pose.csv.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names,
            (std::vector<std::string>{"calib.yaml", "frames.csv", "groundtruth.csv", "left",
                                      "metadata.yaml", "odometry.csv", "right", "robot.yaml"}));
  for (const char* pipeline : {"stereo-vo.yaml", "stereo-vo-ekf.yaml"}) {
    const std::string original =
        Run(std::string("syn-") + pipeline, spec, pipeline, "--max-frames 40");
    const std::string imported = Run(std::string("syn-imp-") + pipeline, "native:" + dir, pipeline);
    ExpectSameTrajectoryFiles(original, imported, true);
  }
}

// KITTI: the imported folder keeps the kitti_camera0 convention (metadata.yaml trajectory_*), so
// the run writes the same KITTI-frame files. Encoders simulated by the kitti source are kept as
// ticks (odometry.csv), so the fused run matches too.
TEST_F(DatasetConvertTest, ImportKittiGivesTheSameTrajectoryFiles) {
  SKIP_WITHOUT(KittiDir());
  const std::string spec = "kitti:" + KittiDir() + "?simulate_encoders=true";
  const std::string dir = Import("imp-kitti", spec);
  EXPECT_NE(ReadFile(dir + "/metadata.yaml").find("trajectory_frame: \"kitti_camera0\""),
            std::string::npos);
  EXPECT_EQ(std::count_if(fs::directory_iterator(dir + "/left"), fs::directory_iterator(),
                          [](const fs::directory_entry&) { return true; }),
            51);
  for (const char* pipeline : {"stereo-vo.yaml", "stereo-vo-ekf.yaml"}) {
    const std::string original = Run(std::string("kitti-") + pipeline, spec, pipeline);
    const std::string imported =
        Run(std::string("kitti-imp-") + pipeline, "native:" + dir, pipeline);
    ExpectSameTrajectoryFiles(original, imported, true);
  }
}

TEST_F(DatasetConvertTest, ImportEurocGivesTheSameTrajectoryFiles) {
  SKIP_WITHOUT(EurocDir());
  const std::string spec = "euroc:" + EurocDir() + "?simulate_encoders=true";
  const std::string dir = Import("imp-euroc", spec);
  for (const char* pipeline : {"stereo-vo.yaml", "stereo-vo-ekf.yaml"}) {
    const std::string original = Run(std::string("euroc-") + pipeline, spec, pipeline);
    const std::string imported =
        Run(std::string("euroc-imp-") + pipeline, "native:" + dir, pipeline);
    ExpectSameTrajectoryFiles(original, imported, true);
  }
}

// A bag written by ROS's own library (python3-rosbag, tests/sources/rosbag_make_bags.py).
TEST_F(DatasetConvertTest, ImportRosbagGivesTheSameTrajectoryFiles) {
  const std::string bag_dir = root_ + "/bag";
  fs::create_directories(bag_dir);
  const std::string bag = bag_dir + "/bag.bag";
  const auto r = RunCommand("/usr/bin/python3 " + SourceDir() +
                            "/tests/sources/rosbag_make_bags.py ros1-native " + native_ + " " +
                            bag + " --odometry ticks");
  ASSERT_EQ(r.exit_code, 0) << r.output << "\n(needs python3-rosbag: bash .ci/setup.sh)";
  // The wheel model beside the bag, as the rosbag source reads it.
  fs::copy_file(native_ + "/robot.yaml", bag_dir + "/robot.yaml",
                fs::copy_options::overwrite_existing);
  const std::string spec = "rosbag:" + bag;
  const std::string dir = Import("imp-rosbag", spec);
  for (const char* pipeline : {"stereo-vo.yaml", "stereo-vo-ekf.yaml"}) {
    const std::string original = Run(std::string("bag-") + pipeline, spec, pipeline);
    const std::string imported = Run(std::string("bag-imp-") + pipeline, "native:" + dir, pipeline);
    ExpectSameTrajectoryFiles(original, imported, true);
  }
}

// ---------------------------------------------------------------------------------------------
// Export, read back by our own source plugins.

// The bag carries everything the native folder has (ticks, ground truth, mounting): same files.
TEST_F(DatasetConvertTest, ExportRosbagReadBackGivesTheSameTrajectoryFiles) {
  const std::string spec = Export("exp-rosbag", native_, "rosbag");
  ASSERT_EQ(spec, "rosbag:" + root_ + "/exp-rosbag/sequence.bag");
  EXPECT_TRUE(fs::exists(root_ + "/exp-rosbag/robot.yaml"));
  for (const char* pipeline : {"stereo-vo.yaml", "stereo-vo-ekf.yaml"}) {
    const std::string original = Run(std::string("n-") + pipeline, "native:" + native_, pipeline);
    const std::string back = Run(std::string("rosbag-back-") + pipeline, spec, pipeline);
    ExpectSameTrajectoryFiles(original, back, true);
  }
}

// KITTI holds no wheel odometry: dropped with a note, and the original compared with is the
// sequence without it. The kitti source writes trajectory.tum/.kitti in KITTI's camera-0 frame and
// the native source in the robot frame, so the robot-frame files are compared (byte-identical).
TEST_F(DatasetConvertTest, ExportKittiReadBackGivesTheSameTrajectory) {
  std::string output;
  Export("exp-kitti-ticks", native_, "kitti", &output);
  EXPECT_NE(output.find("76 wheel odometry samples dropped"), std::string::npos) << output;
  const std::string spec = Export("exp-kitti", vision_, "kitti", &output);
  EXPECT_EQ(output.find("dropped"), std::string::npos) << output;
  ASSERT_EQ(spec, "kitti:" + root_ + "/exp-kitti/sequences/00?camera_height_m=0.5");
  const std::string calib = ReadFile(root_ + "/exp-kitti/sequences/00/calib.txt");
  for (const char* key : {"P0: ", "P1: ", "P2: ", "P3: "}) {
    EXPECT_NE(calib.find(key), std::string::npos) << calib;
  }
  EXPECT_EQ(std::count(calib.begin(), calib.end(), '\n'), 4);
  const std::string poses = ReadFile(root_ + "/exp-kitti/poses/00.txt");
  EXPECT_EQ(std::count(poses.begin(), poses.end(), '\n'), 16);
  EXPECT_EQ(poses.substr(0, poses.find('\n')), "1 0 0 0 0 1 0 0 0 0 1 0");
  const std::string original = Run("v-vo", "native:" + vision_, "stereo-vo.yaml");
  const std::string back = Run("kitti-back", spec + "&simulate_encoders=false", "stereo-vo.yaml");
  EXPECT_EQ(ReadFile(back + "/trajectory_robot.tum"), ReadFile(original + "/trajectory_robot.tum"));
  EXPECT_EQ(ReadFile(back + "/groundtruth_robot.tum"),
            ReadFile(original + "/groundtruth_robot.tum"));
}

// EuRoC: no wheel odometry either (the original is the sequence without it). The body of T_BS is
// the native robot frame, so trajectory.tum (the body in the ground truth's world) compares with
// the native run's; the euroc source's own robot frame is the rectified camera's, so
// trajectory_robot.tum does not. Not byte-identical: the euroc source builds body_from_robot
// from T_BS, the rectifying rotation (cv::stereoRectify of this distortion-free pair: the
// identity up to rounding) and its camera mounting, and maps the estimate back through it, which
// changes the last bits (within 1e-12 m and rad).
TEST_F(DatasetConvertTest, ExportEurocReadBackGivesTheSameTrajectory) {
  std::string output;
  Export("exp-euroc-ticks", native_, "euroc", &output);
  EXPECT_NE(output.find("76 wheel odometry samples dropped"), std::string::npos) << output;
  const std::string spec = Export("exp-euroc", vision_, "euroc", &output);
  ASSERT_EQ(spec, "euroc:" + root_ + "/exp-euroc/mav0");
  EXPECT_TRUE(fs::exists(root_ + "/exp-euroc/mav0/state_groundtruth_estimate0/data.csv"));
  EXPECT_TRUE(fs::exists(root_ + "/exp-euroc/mav0/cam1/data/0.png"));
  const std::string original = Run("v-vo", "native:" + vision_, "stereo-vo.yaml");
  const std::string back = Run("euroc-back", spec + "?simulate_encoders=false", "stereo-vo.yaml");
  for (const char* f : {"trajectory.tum", "trajectory.kitti", "groundtruth.tum"}) {
    EXPECT_LT(MaxDifference(ReadFile(back + "/" + f), ReadFile(original + "/" + f)), 1e-12) << f;
  }
}

// ROS's own reader on the exported bag: the index, every message decoded with the classes rebuilt
// from the connection headers, and the fields of the first messages.
TEST_F(DatasetConvertTest, ExportedBagIsReadByPythonRosbag) {
  const std::string spec = Export("exp-rosbag-py", native_, "rosbag");
  const auto r =
      RunCommand("/usr/bin/python3 " + SourceDir() + "/tests/sources/dataset_export_read_bag.py " +
                 root_ + "/exp-rosbag-py/sequence.bag");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::map<std::string, std::string> lines;
  std::istringstream in(r.output);
  std::string line;
  while (std::getline(in, line)) {
    const size_t a = line.find(' ');
    const size_t b = line.find(' ', a + 1);
    const std::string key = line.substr(0, a);
    if (key == "topic" || key == "read") {
      lines[key + " " + line.substr(a + 1, b - a - 1)] = line.substr(b + 1);
    } else {
      lines[key] = line.substr(a + 1);
    }
  }
  // 16 frames and every encoder sample of odometry.csv.
  const std::string odometry = ReadFile(native_ + "/odometry.csv");
  const int64_t ticks_rows = std::count(odometry.begin(), odometry.end(), '\n') - 1;  // header
  EXPECT_EQ(lines["topic /stereo/left/image_raw"], "sensor_msgs/Image 16");
  EXPECT_EQ(lines["topic /stereo/right/image_raw"], "sensor_msgs/Image 16");
  EXPECT_EQ(lines["topic /stereo/left/camera_info"], "sensor_msgs/CameraInfo 16");
  EXPECT_EQ(lines["topic /stereo/right/camera_info"], "sensor_msgs/CameraInfo 16");
  const std::string gt = ReadFile(native_ + "/groundtruth.csv");
  const int64_t gt_rows = std::count(gt.begin(), gt.end(), '\n') - 1;
  EXPECT_GT(gt_rows, 16);  // the scenario's ground truth is sampled faster than the frames
  EXPECT_EQ(lines["topic /groundtruth"], "geometry_msgs/PoseStamped " + std::to_string(gt_rows));
  EXPECT_EQ(lines["topic /tf_static"], "tf2_msgs/TFMessage 1");
  EXPECT_EQ(lines["topic /wheel_ticks"], "std_msgs/Int64MultiArray " + std::to_string(ticks_rows));
  EXPECT_EQ(lines["read /stereo/left/image_raw"], "16");
  EXPECT_EQ(lines["read /wheel_ticks"], std::to_string(ticks_rows));
  // 320x240 mono8, step 320, the first pixel of left/000000.png, stamp 0, frame cam0.
  const cv::Mat left = cv::imread(native_ + "/left/000000.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(left.empty());
  EXPECT_EQ(lines["image.left"],
            "mono8 320 240 320 76800 " + std::to_string(left.at<uint8_t>(0, 0)) + " 0 cam0");
  // Right P: fx, cx, -fx * baseline (fx of a 320 px image and the scenario's 0.12 m baseline).
  const std::string info = lines["info.right"];
  std::istringstream p(info);
  double fx, cx, tx, fy, cy;
  int d_len;
  std::string model;
  p >> fx >> cx >> tx >> fy >> cy >> d_len >> model;
  EXPECT_GT(fx, 100);
  EXPECT_DOUBLE_EQ(-tx / fx, 0.12) << info;
  EXPECT_EQ(d_len, 5);
  EXPECT_EQ(model, "plumb_bob");
  const std::string first_odometry = odometry.substr(odometry.find('\n') + 1);
  std::string expected_ticks = first_odometry.substr(0, first_odometry.find('\n'));
  std::replace(expected_ticks.begin(), expected_ticks.end(), ',', ' ');
  EXPECT_EQ(lines["ticks.first"], expected_ticks);
  EXPECT_EQ(lines["gt.first"].substr(0, 2), "0 ") << lines["gt.first"];
  EXPECT_EQ(lines["tf"].substr(0, 15), "base_link cam0 ") << lines["tf"];
}

// ---------------------------------------------------------------------------------------------
// Odometry poses: a bag whose odometry is nav_msgs/Odometry (/odom, written by python3-rosbag).

// Every field of a CSV line.
std::vector<std::string> CsvFields(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

// Import keeps the /odom poses (odometry_pose.csv), export writes them back as nav_msgs/Odometry:
// the encoder-only and the fused run give byte-identical trajectory files on the bag, on its
// import and on the import's export.
TEST_F(DatasetConvertTest, NavOdometryBagImportAndExportKeepTheOdometryPoses) {
  const std::string bag_dir = root_ + "/navodom-bag";
  fs::create_directories(bag_dir);
  const std::string bag = bag_dir + "/bag.bag";
  auto r = RunCommand("/usr/bin/python3 " + SourceDir() +
                      "/tests/sources/rosbag_make_bags.py ros1-native " + native_ + " " + bag +
                      " --odometry navodom --odom-covariance twist");
  ASSERT_EQ(r.exit_code, 0) << r.output << "\n(needs python3-rosbag: bash .ci/setup.sh)";
  const std::string spec = "rosbag:" + bag + "?odometry=/odom";
  const std::string dir = root_ + "/imp-navodom";
  r = Stereo("dataset import '" + spec + "' --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // One pose per /odom message: the bag has one per encoder sample of the native original.
  const std::string ticks = ReadFile(native_ + "/odometry.csv");
  const int64_t samples = std::count(ticks.begin(), ticks.end(), '\n') - 1;
  EXPECT_NE(r.output.find(std::to_string(samples) + " odometry poses written to odometry_pose.csv"),
            std::string::npos)
      << r.output;
  // The summary line counts the odometry the bag had, not the wheel ticks it did not have.
  EXPECT_NE(r.output.find(" frames, " + std::to_string(samples) + " odometry poses, "),
            std::string::npos)
      << r.output;
  const std::string poses = ReadFile(dir + "/odometry_pose.csv");
  EXPECT_EQ(std::count(poses.begin(), poses.end(), '\n') - 1, samples);
  EXPECT_FALSE(fs::exists(dir + "/odometry.csv"));
  EXPECT_FALSE(fs::exists(dir + "/robot.yaml"));
  EXPECT_NE(ReadFile(dir + "/metadata.yaml").find("odometry: \"odometry poses from the source"),
            std::string::npos);
  // The bag's twist covariance (1e-4 on the diagonal) is kept; its zero pose covariance (ROS:
  // unknown) is left empty.
  const std::vector<std::string> first = CsvFields(poses.substr(
      poses.find('\n') + 1, poses.find('\n', poses.find('\n') + 1) - poses.find('\n') - 1));
  ASSERT_EQ(first.size(), 25u) << poses.substr(0, 2000);
  EXPECT_EQ(first[17], "");
  EXPECT_EQ(first[24].substr(0, 12), "0.0001 0 0 0") << first[24];

  for (const char* pipeline : {"encoder-only.yaml", "stereo-vo-ekf.yaml"}) {
    const std::string original = Run(std::string("navodom-") + pipeline, spec, pipeline);
    const std::string imported =
        Run(std::string("navodom-imp-") + pipeline, "native:" + dir, pipeline);
    ExpectSameTrajectoryFiles(original, imported, true);
    EXPECT_NE(ReadFile(imported + "/manifest.yaml").find("odometry poses"), std::string::npos);
  }
  // The twists integrated (odometry_from=twist): the poses the source made of them are kept.
  const std::string twist_spec = spec + "&odometry_from=twist";
  const std::string twist_dir = Import("imp-navodom-twist", twist_spec);
  ExpectSameTrajectoryFiles(Run("navodom-twist", twist_spec, "encoder-only.yaml"),
                            Run("navodom-twist-imp", "native:" + twist_dir, "encoder-only.yaml"),
                            true);

  // Export to a bag: read back by our rosbag source, the same files again. nav_msgs/Odometry holds
  // a quaternion: the writer picks one whose matrix is the exact one (QuaternionReproducing in
  // rosbag_writer.cc; with Eigen's quaternion of the matrix the trajectories differed in their last
  // bits, 1.4e-16 for stereo-vo-ekf).
  std::string output;
  const std::string back = Export("exp-navodom", dir, "rosbag", &output);
  ASSERT_EQ(back, "rosbag:" + root_ + "/exp-navodom/sequence.bag") << output;
  EXPECT_FALSE(fs::exists(root_ + "/exp-navodom/robot.yaml"));
  for (const char* pipeline : {"encoder-only.yaml", "stereo-vo-ekf.yaml"}) {
    ExpectSameTrajectoryFiles(
        root_ + "/runs/navodom-" + pipeline,
        Run(std::string("navodom-back-") + pipeline, back + "?odometry=/odom", pipeline), true);
  }
  // And by ROS's own reader: every pose a nav_msgs/Odometry with Debian's MD5 sum, the first
  // one's fields as odometry_pose.csv has them, the covariances in place.
  r = RunCommand("/usr/bin/python3 " + SourceDir() + "/tests/sources/dataset_export_read_bag.py " +
                 root_ + "/exp-navodom/sequence.bag");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::map<std::string, std::string> lines;
  std::istringstream in(r.output);
  std::string line;
  while (std::getline(in, line)) {
    const size_t a = line.find(' ');
    const std::string key = line.substr(0, a);
    if (key == "topic" || key == "read") {
      const size_t b = line.find(' ', a + 1);
      lines[key + " " + line.substr(a + 1, b - a - 1)] = line.substr(b + 1);
    } else {
      lines[key] = line.substr(a + 1);
    }
  }
  EXPECT_EQ(lines["topic /odom"], "nav_msgs/Odometry " + std::to_string(samples)) << r.output;
  EXPECT_EQ(lines["read /odom"], std::to_string(samples));
  EXPECT_EQ(lines["odom.md5"], "SAME");
  std::istringstream odom(lines["odom.first"]);
  int64_t stamp = -1;
  std::string frame, child;
  odom >> stamp >> frame >> child;
  EXPECT_EQ(stamp, std::stoll(first[0]));
  EXPECT_EQ(frame, "odom");
  EXPECT_EQ(child, "base_link");
  // x y z, qx qy qz qw (columns 1..7), vx..wz (columns 18..23): the same doubles (the quaternion
  // within a few ulps: the one that gives the exact matrix back).
  std::vector<int> columns = {1, 2, 3, 4, 5, 6, 7, 18, 19, 20, 21, 22, 23};
  for (int column : columns) {
    std::string value;
    odom >> value;
    if (column >= 4 && column <= 7) {
      EXPECT_NEAR(std::stod(value), std::stod(first[column]), 1e-15) << "column " << column;
    } else {
      EXPECT_EQ(std::stod(value), std::stod(first[column])) << "column " << column << ": " << value;
    }
  }
  EXPECT_EQ(lines["odom.covariance"], "0.0 0.0 0.0 0.0001 0.0001 0.0001 0.0 0");
}

// ---------------------------------------------------------------------------------------------
// Refusals.

TEST_F(DatasetConvertTest, OutputFolderRefusedUnlessEmptyOrForced) {
  const std::string out = root_ + "/busy";
  fs::create_directories(out);
  std::ofstream(out + "/keep.txt") << "mine\n";
  auto r = Stereo("dataset import native:" + native_ + " --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("is not empty"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out + "/keep.txt"));
  r = Stereo("dataset export native:" + native_ + " --format kitti --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = Stereo("dataset import native:" + native_ + " --out " + out + " --force --frames 3");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out + "/keep.txt"));
  EXPECT_EQ(ReadFile(out + "/frames.csv").substr(0, 15), "t_ns,left,right");
  // No temporary folder left beside it.
  for (const auto& e : fs::directory_iterator(root_)) {
    EXPECT_EQ(e.path().filename().string().find(".busy."), std::string::npos) << e.path();
  }
  // An empty folder is fine.
  fs::create_directories(root_ + "/empty");
  r = Stereo("dataset import native:" + native_ + " --out " + root_ + "/empty --frames 2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(DatasetConvertTest, BadArgumentsAndInputsGiveClearErrors) {
  auto r = Stereo("dataset export synthetic:straight --format kitti --out " + root_ + "/x1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("only native sequences"), std::string::npos) << r.output;
  r = Stereo("dataset export native:" + native_ + " --format tum --out " + root_ + "/x2");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("expected one of kitti, euroc, rosbag"), std::string::npos) << r.output;
  r = Stereo("dataset import kitti:" + root_ + "/nowhere --out " + root_ + "/x3");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("nowhere"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(root_ + "/x3"));
  r = Stereo("dataset import native:" + native_);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = Stereo("dataset import native:" + native_ + " --out " + native_ + "/inside");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = Stereo("help dataset import");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("stereobench dataset import SPEC --out DIR"), std::string::npos);
  r = Stereo("help dataset export");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--format kitti|euroc|rosbag"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// The native format's additions an import writes, read with their checks.

TEST_F(DatasetConvertTest, TrajectoryKeysAndExactGroundTruthAreCheckedOnRead) {
  const std::string dir = Import("imp-checked", "native:" + native_, "--frames 4");
  const std::string gt = ReadFile(dir + "/groundtruth.csv");
  ASSERT_EQ(gt.substr(0, gt.find('\n')),
            "t_ns,x,y,z,qx,qy,qz,qw,r00,r01,r02,r10,r11,r12,r20,r21,r22");
  {
    const datasets::NativePlayer player(dir, {});
    EXPECT_EQ(player.Info().trajectory.frame, "robot");
    EXPECT_EQ(player.reader().groundtruth().size(), 4u);
  }
  // A rotation matrix that is not the row's quaternion's.
  std::string bad = gt;
  const size_t row = bad.find('\n') + 1;
  const size_t r00 = [&] {
    size_t at = row;
    for (int i = 0; i < 8; ++i) at = bad.find(',', at) + 1;
    return at;
  }();
  bad.replace(r00, bad.find(',', r00) - r00, "0.5");
  std::ofstream(dir + "/groundtruth.csv", std::ios::trunc) << bad;
  try {
    datasets::NativeReader reader(dir);
    ADD_FAILURE() << "a matrix that is not the quaternion's was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput);
    EXPECT_NE(std::string(e.what()).find("groundtruth.csv:2: r00..r22"), std::string::npos)
        << e.what();
  }
  std::ofstream(dir + "/groundtruth.csv", std::ios::trunc) << gt;
  // A trajectory matrix that is not rigid.
  std::string meta = ReadFile(dir + "/metadata.yaml");
  const std::string key = "trajectory_robot_from_body: \"";
  const size_t at = meta.find(key);
  ASSERT_NE(at, std::string::npos) << meta;
  meta.replace(at + key.size(), 1, "2");  // r00 = 2
  std::ofstream(dir + "/metadata.yaml", std::ios::trunc) << meta;
  try {
    datasets::NativePlayer player(dir, {});
    ADD_FAILURE() << "a non-rigid trajectory_robot_from_body was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput);
    EXPECT_NE(std::string(e.what()).find("metadata.yaml: trajectory_robot_from_body: expected 16 "
                                         "numbers, a rigid 4x4 matrix"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace stereobench
