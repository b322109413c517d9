// `stereobench live` end to end: a synthetic image sequence as the camera (paced at its frame
// rate), a pseudo-terminal fed in real time as the encoder port, and the recording replayed with
// `stereobench run --dataset native:DIR`: after a clean end, after SIGINT and after SIGKILL.
#include "live_test_support.h"
#include "stereobench/datasets/native_format.h"

#include <gtest/gtest.h>

#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;
using live_test::OdometryFeeder;
using live_test::PtyPair;
using live_test::ReadFile;
using live_test::WaitFor;

const char* kPipeline = STEREOBENCH_TEST_SOURCE_DIR "/pipelines/orb-pnp-ekf.yaml";

std::string Program() { return live_test::BuildDir() + "/bin/stereobench"; }

// Starts the program with `args`, stdout and stderr into `log`.
pid_t Spawn(const std::vector<std::string>& args, const std::string& log) {
  // Everything is prepared before fork: the child of a threaded process only calls
  // async-signal-safe functions.
  const std::string program = Program();
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// The exit code, -signal when killed by a signal, or -1000 after a timeout (the child is killed).
int Wait(pid_t pid, double timeout_s = 60) {
  int status = 0;
  const bool done = WaitFor([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, timeout_s);
  if (!done) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    return -1000;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

int RunProgram(const std::vector<std::string>& args, const std::string& log) {
  return Wait(Spawn(args, log));
}

// Complete frame lines in frames.csv (header excluded).
int RecordedFrames(const std::string& rec) {
  const std::string text = ReadFile(rec + "/frames.csv");
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return std::max(0, lines - 1);
}

// The live source creates the recording after opening the encoder port and the camera.
bool WaitForOpen(const std::string& rec) {
  return WaitFor([&] { return fs::exists(rec + "/frames.csv"); }, 30);
}

int Lines(const std::string& path) {
  const std::string text = ReadFile(path);
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

std::vector<std::string> LiveArgs(const std::string& seq, const std::string& pty,
                                  const std::string& rec, const std::string& out, double fps) {
  return {"live",       kPipeline,
          "--camera",   "left=" + seq + "/left/%06d.png,right=" + seq + "/right/%06d.png",
          "--odometry", "serial:" + pty + "?baud=115200&protocol=line",
          "--calib",    seq + "/calib.yaml",
          "--robot",    seq + "/robot.yaml",
          "--fps",      std::to_string(fps),
          "--record",   rec,
          "--out",      out};
}

// Replays the recording through `stereobench run` and returns its exit code.
int Replay(const std::string& rec, const std::string& out, const std::string& log) {
  return RunProgram({"run", kPipeline, "--dataset", "native:" + rec, "--out", out, "--quiet"}, log);
}

TEST(LiveEndToEnd, ARecordedRunReplaysToTheIdenticalTrajectory) {
  const std::string dir = live_test::ScratchDir("e2e_record");
  const std::string seq = live_test::SynthSequence(dir + "/seq", 20, 320, 240, 20.0);
  PtyPair pty;
  // The camera runs at the sequence's own 20 fps (1 s), the encoders at their 50 Hz from the
  // moment the recording exists (the port is open by then).
  const pid_t pid =
      Spawn(LiveArgs(seq, pty.slave_path(), dir + "/rec", dir + "/live", 20), dir + "/live.log");
  ASSERT_TRUE(WaitForOpen(dir + "/rec")) << ReadFile(dir + "/live.log");
  OdometryFeeder feeder(pty, seq, live::OdometryProtocol::kLine, 0.0);
  ASSERT_EQ(Wait(pid), 0) << ReadFile(dir + "/live.log");
  feeder.Stop();
  const std::string log = ReadFile(dir + "/live.log");
  // The status line: rates in and out, dropped pairs, encoder packets and pose.
  EXPECT_NE(log.find(" fps  out "), std::string::npos) << log;
  EXPECT_NE(log.find("  dropped "), std::string::npos) << log;
  EXPECT_NE(log.find("encoder pose x "), std::string::npos) << log;
  const std::string manifest = ReadFile(dir + "/live/manifest.yaml");
  EXPECT_NE(manifest.find("captured pairs dropped"), std::string::npos);
  EXPECT_NE(manifest.find("newest wins"), std::string::npos);

  const int frames = Lines(dir + "/live/trajectory.tum");
  EXPECT_EQ(RecordedFrames(dir + "/rec"), frames);
  EXPECT_GT(frames, 10);
  const datasets::NativeReader recorded(dir + "/rec");
  EXPECT_GT(recorded.odometry().size(), 20u);  // encoder samples were recorded

  ASSERT_EQ(Replay(dir + "/rec", dir + "/replay", dir + "/replay.log"), 0)
      << ReadFile(dir + "/replay.log");
  const std::string live_trajectory = ReadFile(dir + "/live/trajectory.tum");
  EXPECT_EQ(ReadFile(dir + "/replay/trajectory.tum"), live_trajectory);
  EXPECT_FALSE(live_trajectory.empty());
}

TEST(LiveEndToEnd, SigintStopsCleanlyAndTheRecordingReplays) {
  const std::string dir = live_test::ScratchDir("e2e_sigint");
  const std::string seq = live_test::SynthSequence(dir + "/seq", 60, 160, 120, 20.0);
  PtyPair pty;
  const pid_t pid =
      Spawn(LiveArgs(seq, pty.slave_path(), dir + "/rec", dir + "/live", 20), dir + "/live.log");
  ASSERT_TRUE(WaitForOpen(dir + "/rec")) << ReadFile(dir + "/live.log");
  OdometryFeeder feeder(pty, seq, live::OdometryProtocol::kLine, 0.0);
  ASSERT_TRUE(WaitFor([&] { return RecordedFrames(dir + "/rec") >= 6; }, 30))
      << ReadFile(dir + "/live.log");
  ::kill(pid, SIGINT);
  ASSERT_EQ(Wait(pid), 0) << ReadFile(dir + "/live.log");
  feeder.Stop();
  const int frames = Lines(dir + "/live/trajectory.tum");
  EXPECT_GE(frames, 6);
  EXPECT_LT(frames, 60);  // it did stop early
  EXPECT_EQ(RecordedFrames(dir + "/rec"), frames);
  EXPECT_TRUE(fs::exists(dir + "/live/manifest.yaml"));
  EXPECT_GT(datasets::NativeReader(dir + "/rec").odometry().size(), 0u);  // closed with samples
  ASSERT_EQ(Replay(dir + "/rec", dir + "/replay", dir + "/replay.log"), 0)
      << ReadFile(dir + "/replay.log");
  EXPECT_EQ(ReadFile(dir + "/replay/trajectory.tum"), ReadFile(dir + "/live/trajectory.tum"));
}

TEST(LiveEndToEnd, SigkillLeavesARecordingThatReplaysAllButAtMostTheLastFrame) {
  const std::string dir = live_test::ScratchDir("e2e_sigkill");
  const std::string seq = live_test::SynthSequence(dir + "/seq", 60, 160, 120, 20.0);
  PtyPair pty;
  const pid_t pid =
      Spawn(LiveArgs(seq, pty.slave_path(), dir + "/rec", dir + "/live", 20), dir + "/live.log");
  ASSERT_TRUE(WaitForOpen(dir + "/rec")) << ReadFile(dir + "/live.log");
  OdometryFeeder feeder(pty, seq, live::OdometryProtocol::kLine, 0.0);
  ASSERT_TRUE(WaitFor([&] { return RecordedFrames(dir + "/rec") >= 8; }, 30))
      << ReadFile(dir + "/live.log");
  ::kill(pid, SIGKILL);
  ASSERT_EQ(Wait(pid), -SIGKILL);
  feeder.Stop();
  // Left images renamed into place before the kill: every one of them but at most the last has
  // its frame line.
  int images = 0;
  for (const auto& entry : fs::directory_iterator(dir + "/rec/left")) {
    images += entry.path().extension() == ".png" ? 1 : 0;
  }
  const int listed = RecordedFrames(dir + "/rec");
  EXPECT_GE(listed, 8);
  EXPECT_GE(listed, images - 1);
  EXPECT_FALSE(fs::exists(dir + "/live/trajectory.tum"));  // the run itself never finished
  ASSERT_EQ(Replay(dir + "/rec", dir + "/replay", dir + "/replay.log"), 0)
      << ReadFile(dir + "/replay.log");
  EXPECT_EQ(Lines(dir + "/replay/trajectory.tum"), listed);
}

}  // namespace
}  // namespace stereobench
