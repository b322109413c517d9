// The private Xvfb: start, connect, stop, and the errors when it cannot be had.
#include "stereobench/viewer/display.h"

#include "stereobench/error.h"
#include "viewer_fixture.h"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace stereobench::viewer {
namespace {

using testing::ChildrenNamed;
using testing::ProcessExists;
using testing::ScopedNoDisplay;

TEST(Display, UnsetOrDeadDisplayIsNotUsable) {
  ScopedNoDisplay no_display;
  EXPECT_FALSE(DisplayIsUsable());
  // A display number nobody serves (Xvfb picks free numbers from 0 upwards).
  EXPECT_FALSE(DisplayIsUsable(":4711"));
}

TEST(Display, XvfbServesItsDisplayAndIsGoneAfterDestruction) {
  int pid = 0;
  std::string name;
  {
    XvfbServer server;
    pid = server.pid();
    name = server.display_name();
    ASSERT_GT(pid, 0);
    ASSERT_EQ(name[0], ':');
    EXPECT_TRUE(DisplayIsUsable(name));
    EXPECT_EQ(ChildrenNamed("Xvfb"), std::vector<int>{pid});
  }
  // Stopped and reaped: not even a zombie is left, and the display is free again.
  EXPECT_FALSE(ProcessExists(pid));
  EXPECT_TRUE(ChildrenNamed("Xvfb").empty());
  EXPECT_FALSE(DisplayIsUsable(name));
}

TEST(Display, MissingXvfbSaysInstallXvfb) {
  XvfbOptions options;
  options.executable = "/nonexistent/bin/Xvfb";
  try {
    XvfbServer server(options);
    ADD_FAILURE() << "started a server that does not exist";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("install xvfb"), std::string::npos) << e.what();
  }
  options.executable = "stereobench-no-such-xvfb";  // looked up in PATH
  EXPECT_THROW(XvfbServer server(options), Error);
}

TEST(Display, ServerThatExitsEarlyIsReportedAndReaped) {
  // `false` exits at once without reporting a display number.
  XvfbOptions options;
  options.executable = "false";
  options.start_timeout_s = 5.0;
  try {
    XvfbServer server(options);
    ADD_FAILURE() << "a server that exited was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIo);
    EXPECT_NE(std::string(e.what()).find("exited"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(ChildrenNamed("false").empty());
}

// Writes an executable shell script standing in for Xvfb.
std::string FakeServer(const testing::TempDir& dir, const std::string& body) {
  const std::string path = dir / "fake-xvfb";
  std::ofstream(path) << "#!/bin/sh\n" << body << "\n";
  std::filesystem::permissions(path, std::filesystem::perms::owner_all);
  return path;
}

TEST(Display, FailedStartQuotesTheServerOutput) {
  testing::TempDir dir;
  XvfbOptions options;
  options.executable = FakeServer(dir, "echo 'fake: cannot open screen' >&2; exit 3");
  try {
    XvfbServer server(options);
    ADD_FAILURE() << "accepted a failing server";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fake: cannot open screen"), std::string::npos)
        << e.what();
  }
}

TEST(Display, SilentServerTimesOutAndIsStopped) {
  testing::TempDir dir;
  XvfbOptions options;
  options.executable = FakeServer(dir, "exec sleep 30");
  options.start_timeout_s = 0.3;
  const auto start = std::chrono::steady_clock::now();
  try {
    XvfbServer server(options);
    ADD_FAILURE() << "accepted a silent server";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIo);
    EXPECT_NE(std::string(e.what()).find("did not report a display number"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_TRUE(ChildrenNamed("sleep").empty()) << "the silent server was not stopped";
}

TEST(Display, XvfbDiesWithAKilledOwner) {
  // A child process starts a server, reports its pid, and is killed with SIGKILL (no
  // destructor runs): PR_SET_PDEATHSIG must take the server down anyway. This process becomes a
  // subreaper, so the orphaned server is re-parented here and its exit can be waited for.
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  int report[2];
  ASSERT_EQ(::pipe(report), 0);
  const pid_t owner = ::fork();
  ASSERT_GE(owner, 0);
  if (owner == 0) {
    ::close(report[0]);
    int xvfb_pid = -1;
    try {
      XvfbServer server;
      xvfb_pid = server.pid();
      [[maybe_unused]] ssize_t n = ::write(report[1], &xvfb_pid, sizeof(xvfb_pid));
      for (;;) ::pause();
    } catch (...) {
      [[maybe_unused]] ssize_t n = ::write(report[1], &xvfb_pid, sizeof(xvfb_pid));
    }
    ::_exit(1);
  }
  ::close(report[1]);
  int xvfb_pid = -1;
  ASSERT_EQ(::read(report[0], &xvfb_pid, sizeof(xvfb_pid)), ssize_t(sizeof(xvfb_pid)));
  ::close(report[0]);
  ASSERT_GT(xvfb_pid, 0);
  EXPECT_TRUE(ProcessExists(xvfb_pid));
  ::kill(owner, SIGKILL);
  int status = 0;
  ::waitpid(owner, &status, 0);
  bool exited = false;
  for (int i = 0; i < 300 && !exited; ++i) {
    exited = ::waitpid(xvfb_pid, &status, WNOHANG) == xvfb_pid;
    if (!exited) ::usleep(10000);
  }
  EXPECT_TRUE(exited) << "Xvfb " << xvfb_pid << " outlived its killed owner";
  if (!exited) {
    ::kill(xvfb_pid, SIGKILL);
    ::waitpid(xvfb_pid, &status, 0);
  }
  ::prctl(PR_SET_CHILD_SUBREAPER, 0);
}

TEST(Display, ScopedDisplaySetsAndRestoresDisplay) {
  {
    ScopedNoDisplay no_display;
    int pid = 0;
    {
      ScopedDisplay display;
      ASSERT_NE(display.private_server(), nullptr);
      pid = display.private_server()->pid();
      ASSERT_NE(std::getenv("DISPLAY"), nullptr);
      EXPECT_EQ(std::string(std::getenv("DISPLAY")), display.display_name());
      EXPECT_TRUE(DisplayIsUsable());
    }
    EXPECT_EQ(std::getenv("DISPLAY"), nullptr);  // unset again, as before
    EXPECT_FALSE(ProcessExists(pid));
  }
  {
    ScopedNoDisplay dead_display(":4711");
    {
      ScopedDisplay display;
      EXPECT_NE(display.private_server(), nullptr);
      EXPECT_NE(std::string(std::getenv("DISPLAY")), ":4711");
    }
    ASSERT_NE(std::getenv("DISPLAY"), nullptr);
    EXPECT_EQ(std::string(std::getenv("DISPLAY")), ":4711");
  }
  {
    // A usable display is used as is: nothing is started.
    XvfbServer server;
    ScopedNoDisplay live_display(server.display_name().c_str());
    ScopedDisplay display;
    EXPECT_EQ(display.private_server(), nullptr);
    EXPECT_EQ(display.display_name(), server.display_name());
    EXPECT_EQ(ChildrenNamed("Xvfb").size(), 1u);
  }
}

}  // namespace
}  // namespace stereobench::viewer
