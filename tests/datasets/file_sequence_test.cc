// FileSequence: on_error fail/skip, frame numbering, the odometry of skipped frames, exceptions of
// a loader turned into the frame's reason; LoadPairInParallel's reasons and exceptions.
#include "stereobench/datasets/file_sequence.h"

#include "stereobench/error.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace stereobench {
namespace datasets {
namespace {

class Recorder : public Logger {
 public:
  void Log(LogLevel, const std::string& m) override { lines.push_back(m); }
  std::vector<std::string> lines;
};

std::vector<FileSequence::Frame> Frames(int n) {
  std::vector<FileSequence::Frame> out;
  for (int i = 0; i < n; ++i) {
    out.push_back({100 * (i + 1), "l" + std::to_string(i) + ".png",
                   "r" + std::to_string(i) + ".png", std::nullopt});
  }
  return out;
}

// Frame 1 cannot be read; frame 2's loader throws.
bool Load(size_t index, cv::Mat* left, cv::Mat* right, std::string* reason) {
  if (index == 1) {
    *reason = "l1.png: cannot decode";
    return false;
  }
  if (index == 2) throw std::runtime_error("out of memory");
  *left = cv::Mat(2, 2, CV_8UC1, cv::Scalar(static_cast<double>(index)));
  *right = *left;
  return true;
}

TEST(FileSequence, SkipsBadFramesAndHandsTheirOdometryOn) {
  Recorder log;
  FileSequence seq("test", /*skip_errors=*/true, HostServices{&log, &SteadyNowNs});
  seq.SetFrames(Frames(4));
  seq.SetOdometry({{50, 1, 1}, {100, 2, 2}, {150, 3, 3}, {250, 4, 4}, {300, 5, 5}, {400, 6, 6}});
  StereoCalibration calibration;
  SourceFrame out;
  ASSERT_TRUE(seq.Next(Load, &calibration, &out));
  EXPECT_EQ(out.frame.index, 0);
  EXPECT_EQ(out.frame.t_ns, 100);
  EXPECT_EQ(out.frame.calibration, &calibration);
  ASSERT_EQ(out.odometry.size(), 2u);  // the first frame: every sample up to its time
  ASSERT_TRUE(seq.Next(Load, &calibration, &out));
  EXPECT_EQ(out.frame.index, 1);  // delivered frames are numbered without gaps
  EXPECT_EQ(out.frame.t_ns, 400);
  EXPECT_EQ(out.frame.left.at<uint8_t>(0, 0), 3);
  ASSERT_EQ(out.odometry.size(), 4u);  // those of the two skipped frames too
  EXPECT_EQ(out.odometry.front().t_ns, 150);
  EXPECT_FALSE(seq.Next(Load, &calibration, &out));
  ASSERT_EQ(seq.skipped().size(), 2u);
  EXPECT_EQ(seq.skipped()[0], "l1.png: cannot decode");
  EXPECT_EQ(seq.skipped()[1], "l2.png: out of memory");
  ASSERT_EQ(log.lines.size(), 2u);
  EXPECT_EQ(log.lines[0], "test: skipping frame: l1.png: cannot decode");
  seq.Clear();
  EXPECT_TRUE(seq.skipped().empty());
  EXPECT_FALSE(seq.Next(Load, &calibration, &out));
}

TEST(FileSequence, FailModeThrowsTheReason) {
  Recorder log;
  FileSequence seq("test", /*skip_errors=*/false, HostServices{&log, &SteadyNowNs});
  seq.SetFrames(Frames(3));
  StereoCalibration calibration;
  SourceFrame out;
  ASSERT_TRUE(seq.Next(Load, &calibration, &out));
  try {
    seq.Next(Load, &calibration, &out);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput);
    EXPECT_STREQ(e.what(), "l1.png: cannot decode");
  }
}

TEST(LoadPairInParallel, LeftReasonFirstAndExceptionsRethrown) {
  cv::Mat l, r;
  std::string reason;
  EXPECT_FALSE(LoadPairInParallel(
      [](int camera, cv::Mat*, std::string* why) {
        *why = camera == 0 ? "left bad" : "right bad";
        return false;
      },
      &l, &r, &reason));
  EXPECT_EQ(reason, "left bad");
  EXPECT_FALSE(LoadPairInParallel(
      [](int camera, cv::Mat*, std::string* why) {
        if (camera == 0) return true;
        *why = "right bad";
        return false;
      },
      &l, &r, &reason));
  EXPECT_EQ(reason, "right bad");
  EXPECT_THROW(LoadPairInParallel(
                   [](int camera, cv::Mat*, std::string*) -> bool {
                     if (camera == 1) throw std::runtime_error("right threw");
                     return true;
                   },
                   &l, &r, &reason),
               std::runtime_error);
  EXPECT_TRUE(LoadPairInParallel(
      [](int camera, cv::Mat* image, std::string*) {
        *image = cv::Mat(1, 1, CV_8UC1, cv::Scalar(camera + 1));
        return true;
      },
      &l, &r, &reason));
  EXPECT_EQ(l.at<uint8_t>(0, 0), 1);
  EXPECT_EQ(r.at<uint8_t>(0, 0), 2);
}

}  // namespace
}  // namespace datasets
}  // namespace stereobench
