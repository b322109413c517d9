// The rosbag source on bags written by ROS's own Python library (python3-rosbag) and, for ROS 2,
// by an independent sqlite3 + CDR writer (tests/sources/rosbag_make_bags.py): the same pipeline
// on the bag and on the original sequence gives byte-identical trajectories; damaged bags are
// refused or counted with a message naming the bag, topic and message.
#include "stereobench/datasets/rosbag.h"
#include "stereobench/error.h"
#include "stereobench/kinematics.h"
#include "tests/common/run_command.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;
namespace ds = datasets;
using test::RunCommand;

std::string BuildDir() {
  const char* env = std::getenv("STEREOBENCH_BUILD_DIR");
  return env != nullptr && env[0] != '\0' ? env : STEREOBENCH_TEST_BUILD_DIR;
}
std::string SourceDir() { return STEREOBENCH_TEST_SOURCE_DIR; }
std::string Stereobench() { return BuildDir() + "/bin/stereobench"; }
std::string KittiDir() {
  const char* env = std::getenv("STEREOBENCH_DATA");
  const std::string data = env != nullptr && env[0] != '\0' ? env : SourceDir() + "/../shared/data";
  return data + "/kitti-odometry/sequences/06";
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// One synthetic sequence and the bags made from it, shared by every test of the suite.
class RosbagTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = (fs::temp_directory_path() / ("sb-rosbag-test-" + std::to_string(::getpid()))).string();
    fs::remove_all(root_);
    fs::create_directories(root_);
    native_ = root_ + "/native";
    const auto r = RunCommand(Stereobench() + " dataset synth --scenario straight --seed 1 --out " +
                              native_ + " --frames 16 --width 320 --height 240");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  // A bag written by the script: `kind` ros1-native | ros2-native, into its own folder.
  static std::string MakeBag(const std::string& name, const std::string& kind,
                             const std::string& options = "") {
    const std::string dir = root_ + "/" + name;
    fs::create_directories(dir);
    const std::string out = kind == "ros2-native" ? dir + "/bag" : dir + "/bag.bag";
    if (fs::exists(out)) return out;
    const auto r =
        RunCommand("/usr/bin/python3 " + SourceDir() + "/tests/sources/rosbag_make_bags.py " +
                   kind + " " + native_ + " " + out + " " + options);
    EXPECT_EQ(r.exit_code, 0) << r.output
                              << "\n(needs python3-rosbag, python3-sensor-msgs, "
                                 "python3-geometry-msgs, python3-nav-msgs, python3-tf2-msgs, "
                                 "python3-pil: bash .ci/setup.sh installs them)";
    return out;
  }

  // Runs `pipeline` on `spec` into root_/runs/NAME; returns the folder.
  static std::string Run(const std::string& name, const std::string& spec,
                         const std::string& pipeline = "stereo-vo-ekf.yaml") {
    const std::string out = root_ + "/runs/" + name;
    fs::remove_all(out);
    const auto r = RunCommand(Stereobench() + " run " + SourceDir() + "/pipelines/" + pipeline +
                              " --dataset '" + spec + "' --out " + out);
    EXPECT_EQ(r.exit_code, 0) << spec << ":\n" << r.output;
    return out;
  }

  // The trajectory of the native original (computed once).
  static const std::string& NativeTrajectory() {
    static const std::string text =
        ReadFile(Run("native", "native:" + native_) + "/trajectory.tum");
    return text;
  }

  static std::string root_, native_;
};
std::string RosbagTest::root_, RosbagTest::native_;

// --------------------------------------------------------------------------------------------
// Same trajectory as the original (stereo-vo-ekf: vision fused with the wheel ticks).

TEST_F(RosbagTest, Ros1Mono8JointStatesSameTrajectoryAsNative) {
  const std::string bag = MakeBag("mono8", "ros1-native");
  const std::string run = Run("mono8", "rosbag:" + bag);
  ASSERT_FALSE(NativeTrajectory().empty());
  // Every frame, image, tick and the mounting (from /tf_static) reach the pipeline unchanged.
  EXPECT_EQ(ReadFile(run + "/trajectory.tum"), NativeTrajectory());
  EXPECT_EQ(ReadFile(run + "/groundtruth.tum"), ReadFile(root_ + "/runs/native/groundtruth.tum"));
  EXPECT_EQ(ReadFile(run + "/map.ply"), ReadFile(root_ + "/runs/native/map.ply"));
}

TEST_F(RosbagTest, Ros1Lz4Bgr8SameTrajectory) {
  const std::string bag = MakeBag("lz4", "ros1-native", "--compression lz4 --encoding bgr8");
  EXPECT_EQ(ReadFile(Run("lz4", "rosbag:" + bag) + "/trajectory.tum"), NativeTrajectory());
}

TEST_F(RosbagTest, Ros1Bz2Rgb8TicksTumGroundTruthNoTfSameTrajectory) {
  const std::string bag =
      MakeBag("bz2", "ros1-native",
              "--compression bz2 --encoding rgb8 --odometry ticks --groundtruth tum --no-tf");
  // No /tf_static: the synthetic rig is forward-looking at 0.5 m, given as a key.
  const std::string run = Run("bz2", "rosbag:" + bag + "?camera_height_m=0.5&groundtruth_file=" +
                                         fs::path(bag).parent_path().string() + "/groundtruth.tum");
  EXPECT_EQ(ReadFile(run + "/trajectory.tum"), NativeTrajectory());
  EXPECT_EQ(ReadFile(run + "/groundtruth.tum"), ReadFile(root_ + "/runs/native/groundtruth.tum"));
  // Without the key the TUM file beside the bag is found.
  ds::RosbagOptions o;
  o.camera_height_m = 0.5;
  ds::RosbagSequence seq(bag, o);
  EXPECT_EQ(seq.groundtruth().size(), 76u);
  EXPECT_EQ(seq.topics().odometry, "/wheel_ticks");
  EXPECT_EQ(seq.ticks().size(), 76u);
}

TEST_F(RosbagTest, Ros1CompressedPngSameTrajectory) {
  const std::string bag = MakeBag("png", "ros1-native", "--encoding png");
  EXPECT_EQ(ReadFile(Run("png", "rosbag:" + bag) + "/trajectory.tum"), NativeTrajectory());
}

TEST_F(RosbagTest, Ros2Sqlite3SameTrajectory) {
  const std::string bag = MakeBag("ros2", "ros2-native");
  EXPECT_EQ(ReadFile(Run("ros2", "rosbag:" + bag) + "/trajectory.tum"), NativeTrajectory());
  // The .db3 file alone reads the same.
  const std::string db3 = bag + "/bag_0.db3";
  EXPECT_EQ(ReadFile(Run("ros2-db3", "rosbag:" + db3) + "/trajectory.tum"), NativeTrajectory());
}

TEST_F(RosbagTest, Ros2CompressedPngSameTrajectory) {
  const std::string bag = MakeBag("ros2png", "ros2-native", "--encoding png");
  EXPECT_EQ(ReadFile(Run("ros2png", "rosbag:" + bag) + "/trajectory.tum"), NativeTrajectory());
}

// KITTI 06 (51 frames) as a ROS 1 bag of PNG CompressedImages and camera_info from calib.txt;
// vision only (the kitti source's encoders are simulated, the bag has none). The run writes its
// trajectory.tum in KITTI's camera-0 frame for kitti: and in the robot frame for rosbag:, so the
// robot-frame trajectory and the map are compared: byte-identical.
TEST_F(RosbagTest, KittiClipBagSameTrajectoryAsKittiSource) {
  if (!fs::exists(KittiDir())) {
    if (std::getenv("STEREOBENCH_REQUIRE_DATA") != nullptr &&
        std::string(std::getenv("STEREOBENCH_REQUIRE_DATA")) == "1") {
      FAIL() << "real data missing: " << KittiDir();
    }
    GTEST_SKIP() << "real data missing: " << KittiDir();
  }
  const std::string bag = root_ + "/kitti/k06.bag";
  fs::create_directories(root_ + "/kitti");
  const auto r =
      RunCommand("/usr/bin/python3 " + SourceDir() +
                 "/tests/sources/rosbag_make_bags.py ros1-kitti " + KittiDir() + " " + bag);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string kitti =
      Run("kitti", "kitti:" + KittiDir() + "?simulate_encoders=false", "stereo-vo.yaml");
  const std::string from_bag =
      Run("kitti-bag", "rosbag:" + bag + "?camera_height_m=1.65", "stereo-vo.yaml");
  const std::string expected = ReadFile(kitti + "/trajectory_robot.tum");
  EXPECT_EQ(std::count(expected.begin(), expected.end(), '\n'), 51);
  EXPECT_EQ(ReadFile(from_bag + "/trajectory_robot.tum"), expected);
  EXPECT_EQ(ReadFile(from_bag + "/map.ply"), ReadFile(kitti + "/map.ply"));
}

// --------------------------------------------------------------------------------------------
// The library on the same bags: topics, counts, pairing, odometry, listing.

TEST_F(RosbagTest, PicksTopicsAndCountsPairs) {
  const std::string bag = MakeBag("mono8", "ros1-native");
  ds::RosbagSequence seq(bag, {});
  EXPECT_EQ(seq.topics().left, "/stereo/left/image_raw");
  EXPECT_EQ(seq.topics().right, "/stereo/right/image_raw");
  EXPECT_EQ(seq.topics().odometry, "/joint_states");
  EXPECT_EQ(seq.topics().groundtruth, "/groundtruth/pose");
  EXPECT_EQ(seq.Info().num_frames, 16);
  EXPECT_EQ(seq.unpaired_left() + seq.unpaired_right(), 0);
  ASSERT_TRUE(seq.Info().robot.has_value());
  EXPECT_EQ(seq.Info().robot->ticks_per_rev, 4096);
  EXPECT_NEAR(seq.Info().calibration.rectified.baseline_m, 0.12, 1e-15);
  EXPECT_NEAR(seq.Info().calibration.robot_from_cam.translation().z(), 0.5, 1e-15);
}

TEST_F(RosbagTest, UnpairedRightImagesAreCountedAndNamed) {
  const std::string bag = MakeBag("unpaired", "ros1-native", "--drop-right 3,7");
  ds::RosbagSequence seq(bag, {});
  EXPECT_EQ(seq.Info().num_frames, 14);
  EXPECT_EQ(seq.unpaired_left(), 2);
  EXPECT_EQ(seq.unpaired_right(), 0);
  std::string all;
  for (const std::string& s : seq.Skipped()) all += s + "\n";
  EXPECT_NE(all.find("topic /stereo/left/image_raw message #3"), std::string::npos) << all;
  EXPECT_NE(all.find("topic /stereo/left/image_raw message #7"), std::string::npos) << all;
  EXPECT_NE(all.find("unpaired"), std::string::npos) << all;
}

TEST_F(RosbagTest, ImagesOutOfOrderRefusedOrCounted) {
  const std::string bag = MakeBag("swapped", "ros1-native", "--swap-left 4");
  try {
    ds::RosbagSequence seq(bag, {});
    FAIL() << "out-of-order stamps accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(bag + ": topic /stereo/left/image_raw message #5"), std::string::npos) << m;
    EXPECT_NE(m.find("out of order"), std::string::npos) << m;
  }
  ds::RosbagOptions skip;
  skip.on_error = ds::OnError::kSkip;
  ds::RosbagSequence seq(bag, skip);
  // Left #5 (stamp of frame 4) is dropped; left #4 (stamp of frame 5) pairs with right 5, so
  // right 4 is alone.
  EXPECT_EQ(seq.Info().num_frames, 15);
  EXPECT_EQ(seq.unpaired_right(), 1);
}

TEST_F(RosbagTest, SixteenBitImagesRefusedWithAClearMessage) {
  const std::string bag = MakeBag("mono16", "ros1-native", "--encoding mono16");
  ds::RosbagSequence seq(bag, {});
  SourceFrame frame;
  try {
    seq.Next(&frame);
    FAIL() << "a mono16 image was read";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("topic /stereo/left/image_raw message #0"), std::string::npos) << m;
    EXPECT_NE(m.find("mono16"), std::string::npos) << m;
    EXPECT_NE(m.find("deeper than 8 bits"), std::string::npos) << m;
  }
}

TEST_F(RosbagTest, TopicOfTheWrongTypeRefused) {
  const std::string bag = MakeBag("mono8", "ros1-native");
  ds::RosbagOptions o;
  o.left = "/joint_states";
  o.right = "/stereo/right/image_raw";
  try {
    ds::RosbagSequence seq(bag, o);
    FAIL() << "a JointState topic accepted as images";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    const std::string m = e.what();
    EXPECT_NE(m.find("left=/joint_states: topic of type sensor_msgs/JointState, expected "
                     "sensor_msgs/Image, sensor_msgs/CompressedImage"),
              std::string::npos)
        << m;
  }
  o.left = "/no/such/topic";
  EXPECT_THROW(ds::RosbagSequence(bag, o), Error);
}

TEST_F(RosbagTest, NavOdometryDecodedAndExposed) {
  for (const std::string kind : {"ros1-native", "ros2-native"}) {
    const std::string bag = MakeBag("odom-" + kind, kind, "--groundtruth odom --odometry none");
    ds::RosbagOptions o;
    o.odometry = "/odom";
    ds::RosbagSequence seq(bag, o);
    // 50 Hz ground truth up to the last frame (t = 1.5 s): 76 poses.
    ASSERT_EQ(seq.odometry_poses().size(), 76u) << kind;
    const ds::RosbagOdometryPose& p = seq.odometry_poses()[10];
    EXPECT_EQ(p.t_ns, 200000000) << kind;
    EXPECT_EQ(p.message.child_frame_id, "base_link");
    EXPECT_NEAR(p.message.pose.translation().x(), 0.08, 1e-9) << kind;
    EXPECT_DOUBLE_EQ(p.message.pose_covariance[35], 0.35);
    EXPECT_DOUBLE_EQ(p.message.linear_velocity.x(), 0.4);
    EXPECT_DOUBLE_EQ(p.message.angular_velocity.z(), 0.2);
    // Not ticks: odometry poses, as published (the host takes their increments).
    EXPECT_TRUE(seq.ticks().empty());
    EXPECT_FALSE(seq.Info().robot.has_value());
    EXPECT_TRUE(seq.Info().has_pose_odometry);
    ASSERT_EQ(seq.pose_odometry().size(), 76u) << kind;
    EXPECT_EQ(seq.pose_odometry()[10].t_ns, 200000000);
    EXPECT_TRUE(seq.pose_odometry()[10].odom_from_robot.isApprox(p.message.pose, 1e-15));
    // The script's placeholder covariance (0.01 * index: not symmetric) is kept but not usable.
    EXPECT_TRUE(seq.pose_odometry()[10].has_pose_covariance);
    EXPECT_FALSE(IsUsableCovariance(seq.pose_odometry()[10].pose_covariance));
    // The same topic as ground truth: its poses at the frame times.
    ds::RosbagOptions gt;
    gt.groundtruth = "/odom";
    ds::RosbagSequence with_gt(bag, gt);
    ASSERT_EQ(with_gt.groundtruth().size(), 76u);
    EXPECT_TRUE(with_gt.Info().has_groundtruth);
    EXPECT_TRUE(with_gt.groundtruth()[10].pose.isApprox(p.message.pose, 1e-15));
    SourceFrame frame;
    ASSERT_TRUE(with_gt.Next(&frame));
    ASSERT_TRUE(frame.world_from_robot_gt.has_value());
  }
}

// The whitespace-separated fields of the listing's line for `topic`.
std::vector<std::string> Row(const std::string& text, const std::string& topic) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind(topic + " ", 0) != 0) continue;
    std::istringstream fields(line);
    std::vector<std::string> out;
    for (std::string f; fields >> f;) out.push_back(f);
    return out;
  }
  return {};
}

TEST_F(RosbagTest, InfoListsTopicsTypesCountsAndRates) {
  const std::string text = ds::DescribeRosbag(MakeBag("mono8", "ros1-native"));
  EXPECT_NE(text.find("ROS 1 bag"), std::string::npos) << text;
  // 16 frames at 10 Hz; joint states at 50 Hz over 1.5 s: 76.
  EXPECT_EQ(
      Row(text, "/stereo/left/image_raw"),
      (std::vector<std::string>{"/stereo/left/image_raw", "sensor_msgs/Image", "16", "10.00"}))
      << text;
  EXPECT_EQ(Row(text, "/joint_states"),
            (std::vector<std::string>{"/joint_states", "sensor_msgs/JointState", "76", "50.00"}))
      << text;
  EXPECT_EQ(Row(text, "/tf_static"),
            (std::vector<std::string>{"/tf_static", "tf2_msgs/TFMessage", "1", "-"}))
      << text;
  EXPECT_NE(text.find("read as: left=/stereo/left/image_raw right=/stereo/right/image_raw"),
            std::string::npos)
      << text;
  // The same through the command line.
  const auto command =
      RunCommand(Stereobench() + " dataset info 'rosbag:" + MakeBag("mono8", "ros1-native") +
                 "?groundtruth=/groundtruth/pose'");
  EXPECT_EQ(command.exit_code, 0) << command.output;
  EXPECT_EQ(Row(command.output, "/stereo/right/camera_info"),
            (std::vector<std::string>{"/stereo/right/camera_info", "sensor_msgs/CameraInfo", "16",
                                      "10.00"}))
      << command.output;
  const auto missing = RunCommand(Stereobench() + " dataset info rosbag:" + root_ + "/none.bag");
  EXPECT_EQ(missing.exit_code, 3);  // bad input data (docs/usage.md)
  EXPECT_NE(missing.output.find(root_ + "/none.bag: no such file"), std::string::npos)
      << missing.output;
  const std::string ros2 = ds::DescribeRosbag(MakeBag("ros2", "ros2-native"));
  EXPECT_NE(ros2.find("ROS 2 bag (sqlite3)"), std::string::npos) << ros2;
  EXPECT_NE(ros2.find("sensor_msgs/CameraInfo"), std::string::npos) << ros2;
}

// camera_info with distortion: the source remaps each image with K, D, R, P and keeps the raw
// model; without distortion the images pass unchanged.
TEST_F(RosbagTest, DistortedCamerasAreRectified) {
  SourceFrame plain, remapped;
  ds::RosbagSequence rectified(MakeBag("mono8", "ros1-native"), {});
  ASSERT_TRUE(rectified.Next(&plain));
  EXPECT_FALSE(rectified.Info().calibration.raw.has_value());
  EXPECT_EQ(rectified.Info().metadata.at("rectified_by_source"), "false");

  ds::RosbagSequence distorted(MakeBag("distorted", "ros1-native", "--distortion -0.2"), {});
  ASSERT_TRUE(distorted.Next(&remapped));
  ASSERT_TRUE(distorted.Info().calibration.raw.has_value());
  EXPECT_EQ(distorted.Info().calibration.raw->left.D[0], -0.2);
  EXPECT_EQ(distorted.Info().metadata.at("rectified_by_source"), "true");
  ASSERT_EQ(remapped.frame.left.size(), plain.frame.left.size());
  // The principal point maps to itself; the image borders move.
  const cv::Point c(160, 120);
  EXPECT_NEAR(remapped.frame.left.at<uint8_t>(c), plain.frame.left.at<uint8_t>(c), 1);
  EXPECT_GT(cv::norm(remapped.frame.left, plain.frame.left, cv::NORM_L1),
            5.0 * plain.frame.left.total());
  // ds::RosbagOptions::rectify = kNever takes the images as they are.
  ds::RosbagOptions no;
  no.rectify = ds::RemapMode::kNever;
  ds::RosbagSequence as_is(MakeBag("distorted", "ros1-native", "--distortion -0.2"), no);
  SourceFrame untouched;
  ASSERT_TRUE(as_is.Next(&untouched));
  EXPECT_EQ(cv::norm(untouched.frame.left, plain.frame.left, cv::NORM_L1), 0.0);
}

// --------------------------------------------------------------------------------------------
// Damaged bags.

std::vector<uint8_t> Bytes(const std::string& path) {
  const std::string s = ReadFile(path);
  return std::vector<uint8_t>(s.begin(), s.end());
}

void WriteBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

TEST_F(RosbagTest, TruncatedBagRefusedOrReadUpToTheCut) {
  const std::string bag = MakeBag("mono8", "ros1-native");
  std::vector<uint8_t> bytes = Bytes(bag);
  bytes.resize(bytes.size() / 2);
  const std::string cut = fs::path(bag).parent_path().string() + "/cut.bag";  // by robot.yaml
  WriteBytes(cut, bytes);
  try {
    ds::RosbagSequence seq(cut, {});
    FAIL() << "a truncated bag was read without complaint";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(cut + ": byte "), std::string::npos) << m;
    EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  }
  ds::RosbagOptions skip;
  skip.on_error = ds::OnError::kSkip;
  ds::RosbagSequence seq(cut, skip);
  EXPECT_GT(seq.Info().num_frames, 3);
  EXPECT_LT(seq.Info().num_frames, 16);
  SourceFrame frame;
  int64_t read = 0;
  while (seq.Next(&frame)) ++read;
  EXPECT_EQ(read, seq.Info().num_frames);
}

// Flips bytes inside the first compressed chunk's data.
void CorruptFirstChunk(const std::string& in, const std::string& out, const std::string& kind) {
  std::vector<uint8_t> bytes = Bytes(in);
  const std::string marker = "compression=" + kind;
  auto it = std::search(bytes.begin(), bytes.end(), marker.begin(), marker.end());
  ASSERT_NE(it, bytes.end());
  const size_t at = static_cast<size_t>(it - bytes.begin()) + 200;
  for (size_t i = 0; i < 64 && at + i < bytes.size(); ++i) bytes[at + i] ^= 0x5A;
  WriteBytes(out, bytes);
}

TEST_F(RosbagTest, BadChunkCompressionRefusedNamingTheChunk) {
  for (const std::string kind : {"lz4", "bz2"}) {
    const std::string bag =
        MakeBag("bad-" + kind, "ros1-native", "--compression " + kind + " --frames 4");
    const std::string bad = root_ + "/bad-" + kind + ".bag";
    CorruptFirstChunk(bag, bad, kind);
    try {
      ds::RosbagSequence seq(bad, {});
      FAIL() << kind << ": a corrupt chunk was read";
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(bad + ": byte "), std::string::npos) << m;
      EXPECT_NE(m.find("chunk (" + kind + "): " + kind + ":"), std::string::npos) << m;
    }
    // The listing still works and reports the damage.
    const std::string info = ds::DescribeRosbag(bad);
    EXPECT_NE(info.find("warning: " + bad), std::string::npos) << info;
  }
}

TEST(RosbagFormats, McapAndNonBagsRefusedWithTheirName) {
  const std::string dir = fs::temp_directory_path().string();
  const std::string mcap = dir + "/sb-rosbag-test.mcap";
  WriteBytes(mcap, {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n', 0, 0, 0, 0});
  try {
    ds::OpenBag(mcap);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("an MCAP file: not supported"), std::string::npos);
  }
  const std::string text = dir + "/sb-rosbag-test.txt";
  WriteBytes(text, {'h', 'e', 'l', 'l', 'o'});
  try {
    ds::OpenBag(text);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a ROS 1 bag of format 2.0"), std::string::npos)
        << e.what();
  }
  fs::remove(mcap);
  fs::remove(text);
}

}  // namespace
}  // namespace stereobench

// --------------------------------------------------------------------------------------------
// Odometry as robots publish it: nav_msgs/Odometry (poses or twists) and JointState velocities.

namespace stereobench {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// The poses of a trajectory.tum, by line.
std::vector<std::vector<double>> ReadTum(const std::string& path) {
  std::vector<std::vector<double>> rows;
  std::istringstream lines(ReadFile(path));
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::vector<double> row;
    for (double v; fields >> v;) row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

// Largest position difference (m) between two trajectory files with the same stamps; fails when
// the stamps or the counts differ.
double MaxPositionDifference(const std::string& a, const std::string& b) {
  const auto ra = ReadTum(a), rb = ReadTum(b);
  EXPECT_EQ(ra.size(), rb.size()) << a << " vs " << b;
  EXPECT_FALSE(ra.empty()) << a;
  double worst = 0;
  for (size_t i = 0; i < std::min(ra.size(), rb.size()); ++i) {
    EXPECT_EQ(ra[i].size(), 8u);
    EXPECT_EQ(ra[i][0], rb[i][0]) << "line " << i;
    for (int k = 1; k <= 3; ++k) worst = std::max(worst, std::abs(ra[i][k] - rb[i][k]));
  }
  return ra.empty() ? 1e9 : worst;
}

// The ATE RMSE (m) of a run folder's metrics.json.
double AteRmse(const std::string& run) {
  const std::string text = ReadFile(run + "/metrics.json");
  const size_t ate = text.find("\"ate\"");
  const size_t rmse = text.find("\"rmse\":", ate);
  EXPECT_NE(rmse, std::string::npos) << run;
  return rmse == std::string::npos ? 1e9 : std::atof(text.c_str() + rmse + 7);
}

// frames.csv rows whose column `name` is 1.
int CountTrue(const std::string& run, const std::string& name) {
  std::istringstream lines(ReadFile(run + "/frames.csv"));
  std::string line;
  int column = -1, count = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::istringstream fields(line);
    for (std::string c; std::getline(fields, c, ',');) cells.push_back(c);
    if (column < 0) {
      column = static_cast<int>(std::find(cells.begin(), cells.end(), name) - cells.begin());
      continue;
    }
    if (column < static_cast<int>(cells.size()) && cells[column] == "1") ++count;
  }
  return count;
}

// /odom whose poses are the run's wheel ticks integrated with the same kinematics (exact arcs):
// the dead-reckoned trajectory is the ticks run's, to rounding.
TEST_F(RosbagTest, NavOdometryPosesDeadReckonLikeTheTicks) {
  const std::string bag = MakeBag("navodom", "ros1-native", "--odometry navodom");
  const std::string ticks = Run("encoders-native", "native:" + native_, "encoder-only.yaml");
  const std::string poses =
      Run("encoders-navodom", "rosbag:" + bag + "?odometry=/odom", "encoder-only.yaml");
  // dataset info says how the topic is read: never picked alone (it is as often ground truth),
  // read as odometry poses when named.
  const std::string unnamed = ds::DescribeRosbag(bag);
  EXPECT_NE(unnamed.find("note: odometry: none (no JointState or ticks topic; nav_msgs/Odometry "
                         "/odom is read as odometry when named with odometry=)"),
            std::string::npos)
      << unnamed;
  ds::RosbagOptions named;
  named.odometry = "/odom";
  const std::string info = ds::DescribeRosbag(bag, named);
  EXPECT_NE(info.find("odometry: /odom (nav_msgs/Odometry) as odometry poses"), std::string::npos)
      << info;
  // Refused needs would have failed the run: pose odometry is odometry.
  EXPECT_LT(MaxPositionDifference(ticks + "/trajectory.tum", poses + "/trajectory.tum"), 1e-6);
  // And it moved (a run that ignored the odometry would stand at the origin).
  const auto rows = ReadTum(poses + "/trajectory.tum");
  ASSERT_EQ(rows.size(), 16u);
  EXPECT_GT(std::hypot(rows.back()[1] - rows.front()[1], rows.back()[2] - rows.front()[2]), 0.3);
  // The twists integrated instead of the poses: the same arcs.
  const std::string twists =
      Run("encoders-navodom-twist", "rosbag:" + bag + "?odometry=/odom&odometry_from=twist",
          "encoder-only.yaml");
  EXPECT_LT(MaxPositionDifference(ticks + "/trajectory.tum", twists + "/trajectory.tum"), 1e-6);
  // The manifest says what the motion prior was.
  EXPECT_NE(ReadFile(poses + "/manifest.yaml").find("odometry poses"), std::string::npos);
}

// The EKF fuses /odom with vision: vision is used, and the fused trajectory beats the odometry
// alone (the synthetic encoders have a 23 % scale error that vision corrects), in both filters
// and with the covariance from the twists.
TEST_F(RosbagTest, EkfFusesNavOdometryWithVision) {
  const std::string bag = MakeBag("navodom", "ros1-native", "--odometry navodom");
  const std::string spec = "rosbag:" + bag + "?odometry=/odom";
  const double alone = AteRmse(Run("navodom-alone", spec, "encoder-only.yaml"));
  const std::string fused = Run("navodom-ekf", spec, "stereo-vo-ekf.yaml");
  EXPECT_GE(CountTrue(fused, "vision_used"), 10) << "of 15 frames after the first";
  const double ekf = AteRmse(fused);
  EXPECT_LT(ekf, 0.8 * alone) << "ekf " << ekf << " m, odometry alone " << alone << " m";
  // The ticks run's EKF, for scale: the pose odometry's default noise is of the same order.
  ASSERT_FALSE(NativeTrajectory().empty());
  const double ticks_ekf = AteRmse(root_ + "/runs/native");
  EXPECT_LT(ekf, 3 * ticks_ekf + 0.01) << "ticks ekf " << ticks_ekf;
  std::cout << "ATE RMSE: odometry alone " << alone << " m, ekf with /odom " << ekf
            << " m, ekf with the ticks " << ticks_ekf << " m\n";

  const std::string cov_bag =
      MakeBag("navodom-cov", "ros1-native", "--odometry navodom --odom-covariance twist");
  const std::string twist_run =
      Run("navodom-ekf-twistcov", "rosbag:" + cov_bag + "?odometry=/odom&odometry_from=twist",
          "stereo-vo-ekf.yaml");
  EXPECT_GE(CountTrue(twist_run, "vision_used"), 10);
  // The twist covariance (1 cm/s per axis, over 20 ms intervals) reached the filter: it trusts the
  // odometry far more than its default noise would, and so ends near the odometry alone (a filter
  // that ignored the covariance would give the run above).
  EXPECT_GT(AteRmse(twist_run), 2 * ekf);
  EXPECT_LT(AteRmse(twist_run), alone);
  std::cout << "ATE RMSE: ekf with /odom twists and their covariance " << AteRmse(twist_run)
            << " m\n";
}

// JointState with wheel velocities only: integrated back into the same ticks (robot.yaml's
// resolution), so the run is the positions run exactly.
TEST_F(RosbagTest, JointStateVelocitiesIntegrateToThePositionsRun) {
  const std::string bag = MakeBag("velocities", "ros1-native", "--odometry velocities");
  ds::RosbagSequence seq(bag, {});
  ASSERT_EQ(seq.ticks().size(), 76u);
  ds::RosbagSequence positions(MakeBag("mono8", "ros1-native"), {});
  ASSERT_EQ(positions.ticks().size(), 76u);
  for (size_t i = 0; i < 76; ++i) {
    // From 0 at the first message: the positions minus the first sample's.
    EXPECT_EQ(seq.ticks()[i].left_ticks,
              positions.ticks()[i].left_ticks - positions.ticks()[0].left_ticks)
        << i;
    EXPECT_EQ(seq.ticks()[i].right_ticks,
              positions.ticks()[i].right_ticks - positions.ticks()[0].right_ticks)
        << i;
  }
  EXPECT_EQ(ReadFile(Run("velocities", "rosbag:" + bag) + "/trajectory.tum"), NativeTrajectory());
}

// ---------------------------------------------------------------------------------------------
// The increment covariance conversions (kinematics.h), with answers worked by hand.

Eigen::Isometry3d Pose(double x, double y, double z, double roll, double pitch, double yaw) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

TEST(OdometryIncrement, TwistOfAnArcIsTheWheelArc) {
  const RobotModel robot{0.1, 0.5, 1000};
  const PlanarDelta d = WheelDelta(robot, 100, 140);
  const double ds = 0.5 * (100 + 140) * 2 * M_PI * 0.1 / 1000;
  const double dt = 0.1;
  const Eigen::Isometry3d m =
      MotionFromTwist(Eigen::Vector3d(ds / dt, 0, 0), Eigen::Vector3d(0, 0, d.dtheta_rad / dt), dt);
  EXPECT_NEAR(m.translation().x(), d.dx_m, 1e-12);
  EXPECT_NEAR(m.translation().y(), d.dy_m, 1e-12);
  EXPECT_NEAR(m.translation().z(), 0.0, 1e-15);
  EXPECT_TRUE(m.linear().isApprox(ToIsometry(d).linear(), 1e-12));
  // No rotation: a straight line.
  const Eigen::Isometry3d straight =
      MotionFromTwist(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero(), 0.5);
  EXPECT_TRUE(straight.translation().isApprox(Eigen::Vector3d(0.5, 1, 1.5)));
}

TEST(OdometryIncrement, PoseCovariancesGiveTheIncrementsBack) {
  // Hand-worked: from the origin, 1 m forward. A heading error of the start (variance 4e-4) moves
  // the end sideways by 1 m x the error: y variance + 4e-4, and y and yaw correlate by 4e-4.
  PoseOdometrySample prev, cur;
  prev.pose_covariance = Matrix6d::Identity() * 1e-4;
  prev.pose_covariance(5, 5) = 4e-4;
  prev.has_pose_covariance = true;
  const Eigen::Isometry3d inc = Pose(1, 0, 0, 0, 0, 0);
  Matrix6d inc_cov = Matrix6d::Identity() * 1e-5;
  cur.odom_from_robot = inc;
  cur.pose_covariance =
      ComposeMotionCovariance(prev.odom_from_robot, prev.pose_covariance, inc, inc_cov);
  cur.has_pose_covariance = true;
  EXPECT_NEAR(cur.pose_covariance(1, 1), 1e-4 + 4e-4 + 1e-5, 1e-15);
  EXPECT_NEAR(cur.pose_covariance(1, 5), 4e-4, 1e-15);
  EXPECT_NEAR(cur.pose_covariance(0, 0), 1e-4 + 1e-5, 1e-15);
  Matrix6d back;
  ASSERT_TRUE(IncrementCovarianceFromPoses(prev, cur, &back));
  EXPECT_TRUE(back.isApprox(inc_cov, 1e-9)) << back;

  // A general case: a tilted, turned start and a correlated increment covariance come back.
  prev.odom_from_robot = Pose(3, -2, 0.5, 0.1, -0.2, 0.9);
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Random() * 0.01;
  prev.pose_covariance = a * a.transpose() + Matrix6d::Identity() * 1e-4;
  a = Eigen::Matrix<double, 6, 6>::Random() * 0.003;
  inc_cov = a * a.transpose() + Matrix6d::Identity() * 1e-6;
  const Eigen::Isometry3d step = Pose(0.4, 0.05, 0.01, 0.02, 0.01, 0.3);
  cur.odom_from_robot = prev.odom_from_robot * step;
  cur.pose_covariance =
      ComposeMotionCovariance(prev.odom_from_robot, prev.pose_covariance, step, inc_cov);
  ASSERT_TRUE(IncrementCovarianceFromPoses(prev, cur, &back));
  EXPECT_TRUE(back.isApprox(inc_cov, 1e-8)) << back << "\nexpected\n" << inc_cov;
  const OdometryIncrement increment = PoseOdometryIncrement(prev, {cur});
  EXPECT_TRUE(increment.has_covariance);
  EXPECT_TRUE(increment.covariance.isApprox(inc_cov, 1e-8));
  EXPECT_TRUE(increment.robot_prev_from_robot_cur.isApprox(step, 1e-12));
  EXPECT_EQ(increment.kind, OdometryIncrement::Kind::kPoses);
  EXPECT_EQ(increment.samples, 1);

  // A publisher's constant covariance says nothing about the increments: refused.
  cur.pose_covariance = prev.pose_covariance;
  EXPECT_FALSE(IncrementCovarianceFromPoses(prev, cur, &back));
}

TEST(OdometryIncrement, UnusableCovariancesAreRecognised) {
  EXPECT_TRUE(IsUsableCovariance(Matrix6d::Identity()));
  EXPECT_FALSE(IsUsableCovariance(Matrix6d::Zero()));  // ROS: unknown
  Matrix6d unknown = Matrix6d::Identity();
  unknown(0, 0) = -1;  // REP 145: unknown
  EXPECT_FALSE(IsUsableCovariance(unknown));
  Matrix6d placeholder;
  for (int k = 0; k < 36; ++k) placeholder(k / 6, k % 6) = 0.01 * k;
  EXPECT_FALSE(IsUsableCovariance(placeholder));  // not symmetric
  Matrix6d nan = Matrix6d::Identity();
  nan(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(IsUsableCovariance(nan));
  Matrix6d indefinite = Matrix6d::Identity();
  indefinite(0, 1) = indefinite(1, 0) = 2;  // |correlation| > 1
  EXPECT_FALSE(IsUsableCovariance(indefinite));
}

TEST(OdometryIncrement, TwistCovariancesScaleWithTheIntervalSquared) {
  // Two intervals of 0.5 s at 1 m/s straight ahead, twist variance 0.04 on every axis: each
  // interval's motion has variance 0.04 x 0.25 = 0.01 per axis; the second interval's start
  // heading error (0.01) moves its 0.5 m sideways: y variance 2 x 0.01 + 0.01 x 0.5^2.
  PoseOdometrySample last, s1, s2;
  last.t_ns = 0;
  s1.t_ns = 500000000;
  s2.t_ns = 1000000000;
  s1.odom_from_robot = Pose(0.5, 0, 0, 0, 0, 0);
  s2.odom_from_robot = Pose(1.0, 0, 0, 0, 0, 0);
  for (PoseOdometrySample* s : {&s1, &s2}) {
    s->has_twist = s->has_twist_covariance = true;
    s->linear_velocity_mps = Eigen::Vector3d(1, 0, 0);
    s->twist_covariance = Matrix6d::Identity() * 0.04;
  }
  Matrix6d cov;
  ASSERT_TRUE(IncrementCovarianceFromTwists(last, {s1, s2}, &cov));
  EXPECT_NEAR(cov(0, 0), 0.02, 1e-15);
  EXPECT_NEAR(cov(1, 1), 0.02 + 0.01 * 0.25, 1e-15);
  EXPECT_NEAR(cov(1, 5), 0.01 * 0.5, 1e-15);
  EXPECT_NEAR(cov(5, 5), 0.02, 1e-15);
  // Without pose covariances the increment takes the twists'.
  const OdometryIncrement inc = PoseOdometryIncrement(last, {s1, s2});
  EXPECT_TRUE(inc.has_covariance);
  EXPECT_TRUE(inc.covariance.isApprox(cov));
  EXPECT_EQ(inc.samples, 2);
  // One sample without a usable twist covariance: none, the fusion plugin's own noise applies.
  s2.twist_covariance = Matrix6d::Zero();
  EXPECT_FALSE(PoseOdometryIncrement(last, {s1, s2}).has_covariance);
  // No sample this frame: the identity.
  const OdometryIncrement still = PoseOdometryIncrement(s2, {});
  EXPECT_EQ(still.samples, 0);
  EXPECT_TRUE(still.robot_prev_from_robot_cur.isApprox(Eigen::Isometry3d::Identity()));
}

}  // namespace
}  // namespace stereobench
