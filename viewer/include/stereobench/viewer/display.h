// An X display for VTK. Debian's VTK 9.1 renders through GLX only (vtkXOpenGLRenderWindow; no
// OSMesa, no EGL), so even off-screen rendering needs an X server. When the process has none,
// the viewer starts a private Xvfb for the duration of one render and stops it afterwards.
#ifndef STEREOBENCH_VIEWER_DISPLAY_H_
#define STEREOBENCH_VIEWER_DISPLAY_H_

#include <memory>
#include <optional>
#include <string>
#include <sys/types.h>

namespace stereobench::viewer {

// True when an X connection to `display_name` (e.g. ":0"; empty: $DISPLAY) can be opened; a
// set but dead $DISPLAY gives false. An unset $DISPLAY with an empty name gives false.
bool DisplayIsUsable(const std::string& display_name = "");

struct XvfbOptions {
  // The server program, looked up in PATH unless it contains a '/'.
  std::string executable = "Xvfb";
  // Screen geometry passed as `-screen 0 <screen>` (WxHxDEPTH); renders larger than the
  // screen still work because VTK renders off-screen into a framebuffer object.
  std::string screen = "1280x1024x24";
  // How long to wait for the server to report its display number and accept a connection (s,
  // > 0).
  double start_timeout_s = 10.0;
};

// A private Xvfb server owned by this object (RAII). The constructor starts
// `Xvfb -displayfd FD -screen 0 <screen> -nolisten tcp -noreset` (the server picks a free display
// number and writes it to FD once it listens), waits until a connection succeeds, and throws
// Error(kConfig) when Xvfb is not installed ("install xvfb") or Error(kIo) when it does not come
// up in time (with the tail of its log). The destructor sends SIGTERM, waits for the process
// (SIGKILL after 5 s), so no server outlives the object. The server also receives SIGTERM if
// the thread that started it dies (PR_SET_PDEATHSIG), so a crash leaves no stray Xvfb either.
class XvfbServer {
 public:
  explicit XvfbServer(const XvfbOptions& options = {});
  ~XvfbServer();
  XvfbServer(const XvfbServer&) = delete;
  XvfbServer& operator=(const XvfbServer&) = delete;

  // ":N", the display the server listens on.
  const std::string& display_name() const { return display_name_; }
  pid_t pid() const { return pid_; }

 private:
  void Stop();

  pid_t pid_ = -1;
  std::string display_name_;
};

// Makes $DISPLAY usable for the lifetime of the object: when the current $DISPLAY can be
// opened nothing is started; otherwise a private XvfbServer is started and $DISPLAY is set to
// it (process-wide, since Xlib reads the variable), and both are undone on destruction (the
// previous $DISPLAY value, or its absence, is restored).
class ScopedDisplay {
 public:
  explicit ScopedDisplay(const XvfbOptions& options = {});
  ~ScopedDisplay();
  ScopedDisplay(const ScopedDisplay&) = delete;
  ScopedDisplay& operator=(const ScopedDisplay&) = delete;

  // The display in use (":N" or the inherited $DISPLAY).
  const std::string& display_name() const { return display_name_; }
  // The private server, or null when the inherited display was usable.
  const XvfbServer* private_server() const { return server_.get(); }

 private:
  std::unique_ptr<XvfbServer> server_;
  std::string display_name_;
  std::optional<std::string> previous_display_;
};

}  // namespace stereobench::viewer

#endif  // STEREOBENCH_VIEWER_DISPLAY_H_
