#include "stereobench/reports/webgl_viewer.h"

#include "stereobench/host/atomic_file.h"
#include "stereobench/host/trajectory_io.h"
#include "stereobench/reports/html_page.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace stereobench {
namespace {

// The viewer: WebGL 1, one program for points and lines, an orbit camera around the bulk of the
// data (5th..95th percentile box of points and trajectories), z up.
constexpr const char* kLibrary = R"JS(
<script>
(function () {
  function decodeF32(b64) {
    var s = atob(b64), n = s.length, u = new Uint8Array(n);
    for (var i = 0; i < n; ++i) u[i] = s.charCodeAt(i);
    return new Float32Array(u.buffer);
  }
  function decodeU8(b64) {
    var s = atob(b64), u = new Uint8Array(s.length);
    for (var i = 0; i < s.length; ++i) u[i] = s.charCodeAt(i);
    return u;
  }
  var SOURCE = [[0.12, 0.47, 0.71], [1.0, 0.5, 0.05], [0.17, 0.63, 0.17], [0.5, 0.5, 0.5]];
  var VIRIDIS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  function viridis(t) {
    t = Math.min(1, Math.max(0, t)) * 4;
    var i = Math.min(3, Math.floor(t)), u = t - i, a = VIRIDIS[i], b = VIRIDIS[i + 1];
    return [(a[0] + u * (b[0] - a[0])) / 255, (a[1] + u * (b[1] - a[1])) / 255,
            (a[2] + u * (b[2] - a[2])) / 255];
  }
  function percentile(v, p) {
    if (!v.length) return 0;
    var s = v.slice().sort(function (a, b) { return a - b; });
    return s[Math.min(s.length - 1, Math.floor(p * (s.length - 1)))];
  }
  function perspective(fovy, aspect, near, far) {
    var f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
    return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
  }
  function lookAt(e, c, up) {
    var z = [e[0] - c[0], e[1] - c[1], e[2] - c[2]], l = Math.hypot(z[0], z[1], z[2]);
    z = [z[0] / l, z[1] / l, z[2] / l];
    var x = [up[1] * z[2] - up[2] * z[1], up[2] * z[0] - up[0] * z[2], up[0] * z[1] - up[1] * z[0]];
    l = Math.hypot(x[0], x[1], x[2]) || 1;
    x = [x[0] / l, x[1] / l, x[2] / l];
    var y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]];
    return [x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
            -(x[0] * e[0] + x[1] * e[1] + x[2] * e[2]), -(y[0] * e[0] + y[1] * e[1] + y[2] * e[2]),
            -(z[0] * e[0] + z[1] * e[1] + z[2] * e[2]), 1];
  }
  function mul(a, b) {
    var o = new Array(16);
    for (var c = 0; c < 4; ++c)
      for (var r = 0; r < 4; ++r) {
        var s = 0;
        for (var k = 0; k < 4; ++k) s += a[k * 4 + r] * b[c * 4 + k];
        o[c * 4 + r] = s;
      }
    return o;
  }
  var VS = "attribute vec3 p; attribute vec3 c; uniform mat4 m; uniform float s; varying vec3 v;" +
           "void main(){ gl_Position = m * vec4(p, 1.0); gl_PointSize = s; v = c; }";
  var FS = "precision mediump float; varying vec3 v; void main(){ gl_FragColor = vec4(v, 1.0); }";
  window.sbViewer = function (id, data) {
    var canvas = document.getElementById(id);
    var gl = canvas.getContext("webgl", {preserveDrawingBuffer: true}) ||
             canvas.getContext("experimental-webgl", {preserveDrawingBuffer: true});
    if (!gl) { canvas.setAttribute("data-status", "error: no WebGL in this browser"); return; }
    function shader(type, src) {
      var s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      return s;
    }
    var prog = gl.createProgram();
    gl.attachShader(prog, shader(gl.VERTEX_SHADER, VS));
    gl.attachShader(prog, shader(gl.FRAGMENT_SHADER, FS));
    gl.linkProgram(prog);
    gl.useProgram(prog);
    var aP = gl.getAttribLocation(prog, "p"), aC = gl.getAttribLocation(prog, "c");
    var uM = gl.getUniformLocation(prog, "m"), uS = gl.getUniformLocation(prog, "s");
    var layers = data.layers.map(function (l) {
      return {name: l.name, xyz: decodeF32(l.xyz), src: decodeU8(l.src), traj: decodeF32(l.traj)};
    });
    var gt = data.gt ? decodeF32(data.gt) : new Float32Array(0);
    // The bulk of the data, not its farthest point.
    var xs = [], ys = [], zs = [];
    layers.forEach(function (l) {
      for (var i = 0; i < l.xyz.length; i += 3) { xs.push(l.xyz[i]); ys.push(l.xyz[i + 1]); zs.push(l.xyz[i + 2]); }
      for (var j = 0; j < l.traj.length; j += 3) { xs.push(l.traj[j]); ys.push(l.traj[j + 1]); zs.push(l.traj[j + 2]); }
    });
    var lo = [percentile(xs, 0.05), percentile(ys, 0.05), percentile(zs, 0.05)];
    var hi = [percentile(xs, 0.95), percentile(ys, 0.95), percentile(zs, 0.95)];
    var zlo = percentile(zs, 0.02), zhi = percentile(zs, 0.98);
    var center = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
    var radius = Math.max(1, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
    var view = {yaw: -2.3, pitch: 0.9, dist: radius * 2.6};
    var bufP = gl.createBuffer(), bufC = gl.createBuffer();
    var layerSel = document.getElementById(id + "-layer"), colorSel = document.getElementById(id + "-color");
    function upload(arr) { gl.bindBuffer(gl.ARRAY_BUFFER, bufP); gl.bufferData(gl.ARRAY_BUFFER, arr, gl.STREAM_DRAW); }
    function colors(arr) { gl.bindBuffer(gl.ARRAY_BUFFER, bufC); gl.bufferData(gl.ARRAY_BUFFER, arr, gl.STREAM_DRAW); }
    function attribs() {
      gl.bindBuffer(gl.ARRAY_BUFFER, bufP); gl.enableVertexAttribArray(aP); gl.vertexAttribPointer(aP, 3, gl.FLOAT, false, 0, 0);
      gl.bindBuffer(gl.ARRAY_BUFFER, bufC); gl.enableVertexAttribArray(aC); gl.vertexAttribPointer(aC, 3, gl.FLOAT, false, 0, 0);
    }
    function solid(n, rgb) {
      var c = new Float32Array(n * 3);
      for (var i = 0; i < n; ++i) { c[3 * i] = rgb[0]; c[3 * i + 1] = rgb[1]; c[3 * i + 2] = rgb[2]; }
      return c;
    }
    function draw() {
      var w = canvas.clientWidth || canvas.width, h = canvas.clientHeight || canvas.height;
      gl.viewport(0, 0, canvas.width, canvas.height);
      gl.clearColor(1, 1, 1, 1);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.enable(gl.DEPTH_TEST);
      var eye = [center[0] + view.dist * Math.cos(view.pitch) * Math.cos(view.yaw),
                 center[1] + view.dist * Math.cos(view.pitch) * Math.sin(view.yaw),
                 center[2] + view.dist * Math.sin(view.pitch)];
      var m = mul(perspective(0.8, w / h, radius * 0.01, radius * 50), lookAt(eye, center, [0, 0, 1]));
      gl.uniformMatrix4fv(uM, false, new Float32Array(m));
      // A ground grid at the lower height percentile, 1, 2, 5 or 10 m per cell.
      var step = Math.pow(10, Math.floor(Math.log10(radius / 2)));
      if (radius / step > 10) step *= 5; else if (radius / step > 5) step *= 2;
      var g = [], n = Math.ceil(radius * 1.5 / step);
      var gx = Math.round(center[0] / step) * step, gy = Math.round(center[1] / step) * step;
      for (var k = -n; k <= n; ++k) {
        g.push(gx + k * step, gy - n * step, zlo, gx + k * step, gy + n * step, zlo);
        g.push(gx - n * step, gy + k * step, zlo, gx + n * step, gy + k * step, zlo);
      }
      upload(new Float32Array(g)); colors(solid(g.length / 3, [0.85, 0.85, 0.85])); attribs();
      gl.uniform1f(uS, 1.0);
      gl.drawArrays(gl.LINES, 0, g.length / 3);
      var l = layers[layerSel ? layerSel.selectedIndex : 0];
      var byHeight = colorSel && colorSel.value === "height";
      var np = l.xyz.length / 3, c = new Float32Array(np * 3);
      for (var i = 0; i < np; ++i) {
        var rgb = byHeight ? viridis((l.xyz[3 * i + 2] - zlo) / Math.max(1e-6, zhi - zlo)) : SOURCE[Math.min(3, l.src[i])];
        c[3 * i] = rgb[0]; c[3 * i + 1] = rgb[1]; c[3 * i + 2] = rgb[2];
      }
      upload(l.xyz); colors(c); attribs();
      gl.uniform1f(uS, 2.5);
      gl.drawArrays(gl.POINTS, 0, np);
      if (gt.length) {
        upload(gt); colors(solid(gt.length / 3, [0, 0, 0])); attribs();
        gl.drawArrays(gl.LINE_STRIP, 0, gt.length / 3);
      }
      upload(l.traj); colors(solid(l.traj.length / 3, [0.84, 0.15, 0.16])); attribs();
      gl.drawArrays(gl.LINE_STRIP, 0, l.traj.length / 3);
      document.getElementById(id + "-scale").textContent = "grid: " + step + " m per cell";
      canvas.setAttribute("data-status", "ok: " + np + " points");
    }
    var drag = null;
    canvas.addEventListener("mousedown", function (e) { drag = [e.clientX, e.clientY]; });
    window.addEventListener("mouseup", function () { drag = null; });
    window.addEventListener("mousemove", function (e) {
      if (!drag) return;
      view.yaw -= (e.clientX - drag[0]) * 0.01;
      view.pitch = Math.max(-1.5, Math.min(1.5, view.pitch + (e.clientY - drag[1]) * 0.01));
      drag = [e.clientX, e.clientY];
      draw();
    });
    canvas.addEventListener("wheel", function (e) {
      e.preventDefault();
      view.dist *= Math.exp(e.deltaY * 0.001);
      draw();
    }, {passive: false});
    if (layerSel) layerSel.addEventListener("change", draw);
    if (colorSel) colorSel.addEventListener("change", draw);
    draw();
  };
})();
</script>
)JS";

std::string Base64Of(const void* data, size_t bytes) {
  return Base64Encode(static_cast<const uint8_t*>(data), bytes);
}

std::string JsString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '<') {
      out += "\\u003c";  // never "</script>" inside the script
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "\"";
}

uint8_t SourceCode(const std::string& origin) {
  if (origin == "stereo_matched") return 0;
  if (origin == "block_matched") return 1;
  if (origin == "tracked") return 2;
  return 3;
}

std::vector<float> Positions(const std::vector<TimedPose>& poses) {
  std::vector<float> out;
  for (const TimedPose& p : poses) {
    for (int k = 0; k < 3; ++k) out.push_back(static_cast<float>(p.pose.translation()(k)));
  }
  return out;
}

// map_points.csv (x_m,y_m,z_m,origin,frame), every k-th row so that at most `max` are kept.
void ReadMapPoints(const std::string& path, size_t max, ViewerLayer* layer) {
  std::istringstream in(ReadFileOrThrow(path));
  std::string line;
  std::vector<std::string> rows;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (!line.empty()) rows.push_back(line);
  }
  const size_t stride = std::max<size_t>(1, (rows.size() + max - 1) / std::max<size_t>(1, max));
  for (size_t i = 0; i < rows.size(); i += stride) {
    std::stringstream ss(rows[i]);
    std::string cell[4];
    for (std::string& c : cell) std::getline(ss, c, ',');
    char* end = nullptr;
    float v[3];
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      v[k] = std::strtof(cell[k].c_str(), &end);
      ok = ok && end != cell[k].c_str();
    }
    if (!ok) continue;
    layer->xyz.insert(layer->xyz.end(), v, v + 3);
    layer->src.push_back(SourceCode(cell[3]));
  }
}

}  // namespace

std::string PointCloudViewerHtml(const std::string& id, const std::string& title,
                                 const std::vector<ViewerLayer>& layers,
                                 const std::vector<float>& groundtruth, bool with_library) {
  std::string html = with_library ? kLibrary : "";
  html += "<figure class=\"sb-viewer\"><div>";
  html += "<label>Run <select id=\"" + id + "-layer\">";
  size_t points = 0;
  for (const ViewerLayer& l : layers) {
    html += "<option>" + EscapeHtml(l.name) + "</option>";
    points += l.src.size();
  }
  html += "</select></label> <label>Colour <select id=\"" + id +
          "-color\"><option value=\"source\">by source</option><option value=\"height\">by "
          "height</option></select></label> <span id=\"" +
          id + "-scale\"></span></div>";
  html += "<canvas id=\"" + id +
          "\" width=\"900\" height=\"520\" style=\"border:1px solid #ccc;max-width:100%\" "
          "data-status=\"pending\"></canvas>";
  html += "<figcaption>" + EscapeHtml(title) +
          " (drag: orbit, wheel: zoom). Points: <span style=\"color:#1f77b4\">descriptor-"
          "matched</span>, <span style=\"color:#ff7f0e\">block-matched</span>, <span "
          "style=\"color:#2ca02c\">tracked</span>, <span style=\"color:#7f7f7f\">detected</span>; "
          "trajectory red, ground truth black; at most " +
          std::to_string(kViewerMaxPointsPerRun) + " points per run (" + std::to_string(points) +
          " embedded).</figcaption></figure>\n";
  html += "<script>sbViewer(" + JsString(id) + ", {layers: [";
  for (size_t i = 0; i < layers.size(); ++i) {
    const ViewerLayer& l = layers[i];
    html += std::string(i ? "," : "") + "{name: " + JsString(l.name) + ", xyz: \"" +
            Base64Of(l.xyz.data(), l.xyz.size() * sizeof(float)) + "\", src: \"" +
            Base64Of(l.src.data(), l.src.size()) + "\", traj: \"" +
            Base64Of(l.trajectory.data(), l.trajectory.size() * sizeof(float)) + "\"}";
  }
  html += "], gt: \"" + Base64Of(groundtruth.data(), groundtruth.size() * sizeof(float)) +
          "\"});</script>\n";
  return html;
}

std::vector<std::string> PointCloudViews(const ExperimentConfig& experiment,
                                         const CompareResult& result) {
  namespace fs = std::filesystem;
  std::vector<std::string> views;
  for (size_t s = 0; s < experiment.sequences.size(); ++s) {
    std::vector<ViewerLayer> layers;
    std::vector<float> gt;
    for (size_t v = 0; v < experiment.variants.size(); ++v) {
      const CompareRun* run = nullptr;
      for (int rep = 0; rep < result.repeats && run == nullptr; ++rep) {
        const CompareRun* r = result.Find(v, s, rep);
        if (r != nullptr && r->has_results()) run = r;
      }
      if (run == nullptr) continue;
      try {
        ViewerLayer layer;
        layer.name = experiment.variants[v].label;
        ReadMapPoints(run->dir + "/map_points.csv", kViewerMaxPointsPerRun, &layer);
        if (layer.src.empty()) continue;
        std::error_code ec;
        const bool robot = fs::is_regular_file(run->dir + "/trajectory_robot.tum", ec);
        layer.trajectory = Positions(
            ReadTrajectory(run->dir + (robot ? "/trajectory_robot.tum" : "/trajectory.tum"),
                           TrajectoryFormat::kTum));
        if (gt.empty() && fs::is_regular_file(run->dir + "/groundtruth_robot.tum", ec)) {
          gt = Positions(
              ReadTrajectory(run->dir + "/groundtruth_robot.tum", TrajectoryFormat::kTum));
        }
        layers.push_back(std::move(layer));
      } catch (const std::exception&) {
        continue;  // the tables' notes already name unreadable runs
      }
    }
    if (layers.empty()) continue;
    views.push_back(PointCloudViewerHtml("sb-cloud-" + std::to_string(s),
                                         "Map and trajectories, " + experiment.sequences[s].label +
                                             " (robot world: x forward, y left, z up)",
                                         layers, gt, views.empty()));
  }
  return views;
}

std::string ReportErrorHookHtml() {
  return R"HTML(<script>
window.sbErrors = [];
window.addEventListener("error", function (e) { window.sbErrors.push(String(e.message)); });
(function () {
  var original = console.error;
  console.error = function () {
    window.sbErrors.push(Array.prototype.join.call(arguments, " "));
    return original.apply(console, arguments);
  };
})();
</script>
)HTML";
}

std::string ReportStatusHtml() {
  return R"HTML(<p id="sb-status" style="color:#888;font-size:small">report-status: pending</p>
<script>
window.addEventListener("load", function () {
  var bad = [], imgs = document.images, views = document.querySelectorAll("canvas");
  for (var i = 0; i < imgs.length; ++i)
    if (!imgs[i].complete || !imgs[i].naturalWidth) bad.push("image " + (i + 1) + " (" + imgs[i].alt + ") did not decode");
  for (var j = 0; j < views.length; ++j) {
    var s = views[j].getAttribute("data-status") || "";
    if (s.indexOf("ok") !== 0) bad.push("viewer " + views[j].id + ": " + s);
  }
  (window.sbErrors || []).forEach(function (e) { bad.push("script error: " + e); });
  var line = bad.length
    ? "report-status: FAILED " + bad.join("; ")
    : "report-status: ok images=" + imgs.length + " viewers=" + views.length;
  document.getElementById("sb-status").textContent = line;
  console.log(line);
});
</script>
)HTML";
}

}  // namespace stereobench
