// The rosbag source on bags written by ROS's own Python library (python3-rosbag) and, for ROS 2,
// by an independent sqlite3 + CDR writer (tests/sources/rosbag_make_bags.py): the same pipeline
// on the bag and on the original sequence gives byte-identical trajectories; damaged bags are
// refused or counted with a message naming the bag, topic and message.
#include "stereobench/datasets/rosbag.h"
#include "stereobench/error.h"
#include "tests/common/run_command.h"

#include <gtest/gtest.h>

#include <algorithm>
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
    // Not fed as ticks: the sequence has no wheel odometry for the host.
    EXPECT_TRUE(seq.ticks().empty());
    EXPECT_FALSE(seq.Info().robot.has_value());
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
