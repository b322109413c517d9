// A generated sequence is all or nothing: a killed `stereobench dataset synth` leaves a folder the
// reader refuses as incomplete (saying how to regenerate it), and a killed cache generation's
// temporary folder is removed by a later one.
#include "stereobench/datasets/native_format.h"
#include "stereobench/datasets/synthetic.h"
#include "stereobench/error.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <spawn.h>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace stereobench {
namespace {

namespace fs = std::filesystem;
using testing_util::SmallOptions;
using testing_util::TempDir;

std::string NativeOpenError(const std::string& dir) {
  try {
    datasets::NativeReader reader(dir);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput) << e.what();
    return e.what();
  }
  ADD_FAILURE() << dir << " opened";
  return "";
}

int CountLines(const std::string& path) {
  std::ifstream in(path);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

TEST(Completeness, KilledDatasetSynthIsRefusedAsIncomplete) {
  TempDir tmp;
  const std::string out = tmp / "seq";
  const std::string binary = testing_util::BuildDir() + "/bin/stereobench";
  ASSERT_TRUE(fs::exists(binary)) << binary;
  // The loop scenario at 320x240: 385 frames, seconds of work; killed after a few.
  std::vector<std::string> args = {binary,   "dataset", "synth",   "--scenario", "loop",
                                   "--seed", "3",       "--width", "320",        "--height",
                                   "240",    "--out",   out};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, binary.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool exited = false;
  int status = 0;
  while (CountLines(out + "/frames.csv") < 4) {  // the header and 3 frames
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    ASSERT_LT(std::chrono::steady_clock::now(), deadline);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_FALSE(exited) << "the generation ended before it could be killed";
  ::kill(pid, SIGKILL);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));

  // Every frame it lists is whole, yet the sequence is refused.
  const std::string message = NativeOpenError(out);
  EXPECT_NE(message.find(out + ": incomplete sequence: its generation was interrupted after "),
            std::string::npos)
      << message;
  EXPECT_NE(message.find(out + "/INCOMPLETE is still there"), std::string::npos) << message;
  EXPECT_NE(message.find("Regenerate it: remove " + out +
                         ", then run stereobench dataset synth --scenario loop --seed 3"),
            std::string::npos)
      << message;
  for (const char* option : {" --width 320", " --height 240", " --out "}) {
    EXPECT_NE(message.find(option), std::string::npos) << option << ": " << message;
  }
  EXPECT_EQ(message.find("--frames"), std::string::npos) << message;  // the scenario's default
  // Through the native source's player too.
  EXPECT_THROW(datasets::NativePlayer(out, datasets::NativeReadOptions{}), Error);
}

TEST(Completeness, WriterMarksTheSequenceIncompleteUntilClosed) {
  TempDir tmp;
  StereoCalibration calib;
  calib.rectified = {40, 40, 15.5, 11.5, 0.1, 32, 24};
  datasets::NativeMetadata meta;
  meta.fields = {{"generator", "stereobench-synthetic"}, {"scenario", "straight"}, {"seed", "2"}};
  meta.parameters = {{"scenario", "straight"}, {"seed", "2"}, {"frames", "7"}};
  const cv::Mat image(24, 32, CV_8UC1, cv::Scalar(90));
  {
    datasets::NativeWriter writer(tmp / "gen", calib, std::nullopt, meta);
    writer.AppendFrame(0, image, image);
    writer.AppendFrame(100, image, image);
    const std::string message = NativeOpenError(tmp / "gen");
    EXPECT_NE(message.find("interrupted after 2 frames"), std::string::npos) << message;
    EXPECT_NE(message.find("stereobench dataset synth --scenario straight --seed 2 --frames 7 "
                           "--out " +
                           tmp / "gen"),
              std::string::npos)
        << message;
    writer.Close();
  }
  EXPECT_FALSE(fs::exists(tmp / "gen/INCOMPLETE"));
  EXPECT_EQ(datasets::NativeReader(tmp / "gen").frames().size(), 2u);

  // A recording (the live source) replays what a killed recorder left, as before.
  meta.fields = {{"generator", "stereobench-live"}};
  datasets::NativeWriter recorder(tmp / "rec", calib, std::nullopt, meta);
  recorder.AppendFrame(0, image, image);
  EXPECT_TRUE(fs::exists(tmp / "rec/INCOMPLETE"));
  EXPECT_EQ(datasets::NativeReader(tmp / "rec").frames().size(), 1u);
}

// The pid of a process that has exited.
pid_t DeadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

std::string Host() {
  char name[256] = {0};
  ::gethostname(name, sizeof(name) - 1);
  return name;
}

TEST(Completeness, CacheGenerationRemovesStaleTemporaries) {
  TempDir cache;
  const fs::path parent = fs::path(cache.path()) / "synthetic";
  const auto make = [&](const std::string& name, const std::string& marker) {
    fs::create_directories(parent / name / "left");
    testing_util::WriteAll((parent / name / "frames.csv").string(), "t_ns,left,right\n0,left/0");
    if (!marker.empty()) testing_util::WriteAll((parent / name / "INCOMPLETE").string(), marker);
    return parent / name;
  };
  const std::string host = Host();
  const pid_t dead = DeadPid();
  // Killed: its writer, on this host, is gone.
  const fs::path killed = make(".tmp-a-" + std::to_string(dead) + "-0",
                               "writer_pid: " + std::to_string(dead) + "\nwriter_host: " + host +
                                   "\ngenerator: stereobench-synthetic\n");
  // Abandoned: nothing written for two hours (no marker: an older writer's).
  const fs::path abandoned = make(".tmp-b-1-0", "");
  const auto two_hours_ago = fs::file_time_type::clock::now() - std::chrono::hours(2);
  for (const fs::path& p : {abandoned, abandoned / "frames.csv", abandoned / "left"}) {
    fs::last_write_time(p, two_hours_ago);
  }
  // In progress: this process's own, or another host's whose pid means nothing here.
  const fs::path running =
      make(".tmp-c-" + std::to_string(::getpid()) + "-0",
           "writer_pid: " + std::to_string(::getpid()) + "\nwriter_host: " + host + "\n");
  const fs::path elsewhere =
      make(".tmp-d-" + std::to_string(dead) + "-0",
           "writer_pid: " + std::to_string(dead) + "\nwriter_host: not-" + host + "\n");

  bool generated = false;
  const std::string dir =
      datasets::EnsureSyntheticSequence(SmallOptions("straight", 4, 2), cache.path(), &generated);
  EXPECT_TRUE(generated);
  EXPECT_FALSE(fs::exists(killed));
  EXPECT_FALSE(fs::exists(abandoned));
  EXPECT_TRUE(fs::exists(running));
  EXPECT_TRUE(fs::exists(elsewhere));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "INCOMPLETE"));
  EXPECT_EQ(datasets::NativeReader(dir).frames().size(), 2u);
}

}  // namespace
}  // namespace stereobench
