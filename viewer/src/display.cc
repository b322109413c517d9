#include "stereobench/viewer/display.h"

#include "stereobench/error.h"

#include <X11/Xlib.h>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <sstream>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace stereobench::viewer {
namespace {

using Clock = std::chrono::steady_clock;

// The full path of `program`: itself when it names a path, else the first PATH entry holding an
// executable of that name; empty when there is none.
std::string FindExecutable(const std::string& program) {
  if (program.find('/') != std::string::npos) {
    return ::access(program.c_str(), X_OK) == 0 ? program : std::string();
  }
  const char* path_env = std::getenv("PATH");
  std::stringstream path(path_env ? path_env : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(path, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

// The end of what the server wrote to `log_fd` (an unlinked file), to explain a failed start.
std::string LogTail(int log_fd, size_t max_chars = 1500) {
  struct stat info;
  if (::fstat(log_fd, &info) != 0) return "(no output)";
  const off_t size = info.st_size;
  const off_t start = size > static_cast<off_t>(max_chars) ? size - max_chars : 0;
  std::string text(static_cast<size_t>(size - start), '\0');
  const ssize_t got = ::pread(log_fd, text.data(), text.size(), start);
  text.resize(got > 0 ? static_cast<size_t>(got) : 0);
  if (start > 0) text = "..." + text;
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text.empty() ? std::string("(no output)") : text;
}

void CloseFd(int* fd) {
  if (*fd >= 0) ::close(*fd);
  *fd = -1;
}

}  // namespace

bool DisplayIsUsable(const std::string& display_name) {
  const char* name = display_name.empty() ? std::getenv("DISPLAY") : display_name.c_str();
  if (name == nullptr || name[0] == '\0') return false;
  Display* display = XOpenDisplay(name);
  if (display == nullptr) return false;
  XCloseDisplay(display);
  return true;
}

XvfbServer::XvfbServer(const XvfbOptions& options) {
  if (!(options.start_timeout_s > 0.0)) {
    throw Error(ErrorCode::kConfig, "xvfb.start_timeout_s = " +
                                        std::to_string(options.start_timeout_s) + ", must be > 0");
  }
  const std::string executable = FindExecutable(options.executable);
  if (executable.empty()) {
    throw Error(ErrorCode::kConfig,
                "no X display and '" + options.executable +
                    "' was not found in PATH: install xvfb (Debian: apt-get install xvfb) or set "
                    "DISPLAY to a running X server");
  }

  // The server's output goes to a log file, read back only to explain a failed start. It is
  // unlinked at once, so nothing is left in /tmp whatever happens to either process.
  char log_template[] = "/tmp/stereobench-xvfb-XXXXXX.log";
  int log_fd = ::mkostemps(log_template, 4, O_CLOEXEC);
  if (log_fd < 0) {
    throw Error(ErrorCode::kIo,
                std::string("/tmp: cannot create the Xvfb log file: ") + std::strerror(errno));
  }
  ::unlink(log_template);

  // display_pipe: Xvfb writes "N\n" there once it listens (-displayfd). exec_pipe: the child
  // writes errno there when exec fails; on success close-on-exec closes it, giving EOF.
  int display_pipe[2] = {-1, -1};
  int exec_pipe[2] = {-1, -1};
  if (::pipe2(display_pipe, O_CLOEXEC) != 0 || ::pipe2(exec_pipe, O_CLOEXEC) != 0) {
    const std::string reason = std::strerror(errno);
    CloseFd(&display_pipe[0]);
    CloseFd(&display_pipe[1]);
    CloseFd(&log_fd);
    throw Error(ErrorCode::kIo, "cannot create pipes to start Xvfb: " + reason);
  }

  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  // -noreset: by default an X server regenerates itself when its last client disconnects, and
  // connections attempted during that reset fail; our readiness probe is such a last client.
  std::vector<std::string> args = {executable,  "-displayfd", std::to_string(display_pipe[1]),
                                   "-screen",   "0",          options.screen,
                                   "-nolisten", "tcp",        "-noreset"};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  const pid_t parent_pid = ::getpid();

  const pid_t pid = ::fork();
  if (pid == 0) {
    // If the starting thread dies (crash, kill -9 of the viewer), the server goes with it.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent_pid) ::_exit(1);
    sigset_t all;
    sigemptyset(&all);
    ::sigprocmask(SIG_SETMASK, &all, nullptr);
    ::signal(SIGTERM, SIG_DFL);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGHUP, SIG_DFL);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, 0);
    ::dup2(log_fd, 1);
    ::dup2(log_fd, 2);
    ::fcntl(display_pipe[1], F_SETFD, 0);  // keep the -displayfd end across exec
    ::execv(argv[0], argv.data());
    const int exec_errno = errno;
    [[maybe_unused]] ssize_t ignored = ::write(exec_pipe[1], &exec_errno, sizeof(exec_errno));
    ::_exit(127);
  }
  const int fork_errno = errno;
  CloseFd(&display_pipe[1]);
  CloseFd(&exec_pipe[1]);
  if (pid < 0) {
    CloseFd(&display_pipe[0]);
    CloseFd(&exec_pipe[0]);
    CloseFd(&log_fd);
    throw Error(ErrorCode::kIo,
                std::string("cannot fork to start Xvfb: ") + std::strerror(fork_errno));
  }
  pid_ = pid;

  // From here on, any failure must stop the child before throwing.
  const auto fail = [&](const std::string& what) {
    CloseFd(&display_pipe[0]);
    CloseFd(&exec_pipe[0]);
    Stop();  // first, so that the log holds everything the server wrote
    const std::string log = LogTail(log_fd);
    CloseFd(&log_fd);
    throw Error(ErrorCode::kIo, what + "; Xvfb output: " + log);
  };

  int exec_errno = 0;
  ssize_t n;
  do {
    n = ::read(exec_pipe[0], &exec_errno, sizeof(exec_errno));
  } while (n < 0 && errno == EINTR);
  CloseFd(&exec_pipe[0]);
  if (n == static_cast<ssize_t>(sizeof(exec_errno))) {
    fail("cannot execute " + executable + ": " + std::strerror(exec_errno) +
         " (install xvfb, or set DISPLAY to a running X server)");
  }

  const Clock::time_point deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(options.start_timeout_s));
  std::string number;
  while (number.empty() || number.back() != '\n') {
    const auto left_ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left_ms <= 0) {
      fail("Xvfb did not report a display number within " +
           std::to_string(options.start_timeout_s) + " s");
    }
    pollfd poll_fd{display_pipe[0], POLLIN, 0};
    const int ready = ::poll(&poll_fd, 1, static_cast<int>(left_ms));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;  // timeout: the loop condition reports it
    char buffer[32];
    const ssize_t got = ::read(display_pipe[0], buffer, sizeof(buffer));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) fail("Xvfb exited before reporting a display number");
    number.append(buffer, static_cast<size_t>(got));
  }
  CloseFd(&display_pipe[0]);
  number.pop_back();
  if (number.empty() || number.find_first_not_of("0123456789") != std::string::npos) {
    fail("Xvfb reported an unexpected display number '" + number + "'");
  }
  display_name_ = ":" + number;

  // The number is written once the server listens; a connection confirms it serves clients.
  while (!DisplayIsUsable(display_name_)) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      fail("Xvfb on " + display_name_ + " exited before accepting connections");
    }
    if (Clock::now() > deadline) {
      fail("Xvfb on " + display_name_ + " did not accept a connection within " +
           std::to_string(options.start_timeout_s) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  CloseFd(&log_fd);
}

XvfbServer::~XvfbServer() { Stop(); }

void XvfbServer::Stop() {
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    const Clock::time_point deadline = Clock::now() + std::chrono::seconds(5);
    bool reaped = false;
    while (!reaped && Clock::now() < deadline) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_ || (r < 0 && errno == ECHILD)) {
        reaped = true;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
    if (!reaped) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
    }
    pid_ = -1;
  }
}

ScopedDisplay::ScopedDisplay(const XvfbOptions& options) {
  const char* current = std::getenv("DISPLAY");
  if (current != nullptr) previous_display_ = std::string(current);
  if (DisplayIsUsable()) {
    display_name_ = *previous_display_;
    return;
  }
  server_ = std::make_unique<XvfbServer>(options);
  display_name_ = server_->display_name();
  ::setenv("DISPLAY", display_name_.c_str(), 1);
}

ScopedDisplay::~ScopedDisplay() {
  if (server_ == nullptr) return;
  if (previous_display_) {
    ::setenv("DISPLAY", previous_display_->c_str(), 1);
  } else {
    ::unsetenv("DISPLAY");
  }
  server_.reset();
}

}  // namespace stereobench::viewer
