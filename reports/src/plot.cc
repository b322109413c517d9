#include "stereobench/reports/plot.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <utility>

namespace stereobench {
namespace {

const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kGrid(228, 228, 228);
constexpr const char* kFace = "sans";
constexpr int kLeftMargin = 78;
constexpr int kLegendGap = 14;  // between the plot area and the legend / colour bar

struct Tick {
  double value;
  std::string label;
};

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool Empty() const { return !(lo <= hi); }
};

// 1, 2 or 5 times a power of ten, close to `raw`.
double NiceStep(double raw) {
  if (!(raw > 0) || !std::isfinite(raw)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * p;
}

std::vector<Tick> MakeTicks(double lo, double hi, double target_count) {
  const double step = NiceStep((hi - lo) / target_count);
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  std::vector<Tick> ticks;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
    const double snapped = std::round(v / step) * step;
    char buf[48];
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, snapped == 0 ? 0.0 : snapped);
    ticks.push_back(Tick{snapped, buf});
    if (ticks.size() > 50) break;  // a guard against degenerate ranges
  }
  return ticks;
}

// Fixes empty or zero-width ranges, then adds a margin.
void Pad(Range* r, double margin_fraction) {
  if (r->Empty()) {
    r->lo = 0.0;
    r->hi = 1.0;
    return;
  }
  if (r->hi - r->lo < 1e-12 * std::max(1.0, std::fabs(r->hi))) {
    const double half = std::max(0.5, 0.1 * std::fabs(r->hi));
    r->lo -= half;
    r->hi += half;
    return;
  }
  const double m = margin_fraction * (r->hi - r->lo);
  r->lo -= m;
  r->hi += m;
}

void RoundOutToTicks(Range* r, double target_count) {
  const double step = NiceStep((r->hi - r->lo) / target_count);
  r->lo = std::floor(r->lo / step + 1e-9) * step;
  r->hi = std::ceil(r->hi / step - 1e-9) * step;
}

// A y range that starts at 0 when asked and no value is below 0: the margin and the rounding
// to ticks go upwards only.
Range YRange(Range yr, bool from_zero, double target_ticks) {
  const bool zero = from_zero && !yr.Empty() && yr.lo >= 0;
  if (zero) yr.lo = 0.0;
  Pad(&yr, 0.05);
  RoundOutToTicks(&yr, target_ticks);
  if (zero) yr.lo = 0.0;
  return yr;
}

void CheckSize(const PlotOptions& o) {
  if (o.width_px < 200 || o.height_px < 150 || o.width_px > 20000 || o.height_px > 20000) {
    throw Error(ErrorCode::kConfig, "plot size " + std::to_string(o.width_px) + "x" +
                                        std::to_string(o.height_px) +
                                        " px: width must be 200..20000 and height 150..20000");
  }
}

cv::Scalar ColorOf(const cv::Scalar& given, size_t index) {
  return given[0] < 0 ? PlotColor(index) : given;
}

double TickFont(const PlotOptions& o) { return 30.0 * o.font_scale; }

struct LegendEntry {
  std::string name;
  cv::Scalar color;
  enum Kind { kLine, kDashed, kDotted, kBox, kBand } kind;
};

// Text widths, measured with the same face and size as drawn.
double TextWidth(const std::string& text, double size) {
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
  cairo_t* cr = cairo_create(s);
  cairo_select_font_face(cr, kFace, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  cairo_destroy(cr);
  cairo_surface_destroy(s);
  return e.x_advance;
}

double LineHeight(const PlotOptions& o) { return TickFont(o) * 1.6; }

cv::Size LegendSize(const PlotOptions& o, const std::vector<LegendEntry>& entries) {
  if (!o.legend || entries.empty()) return {0, 0};
  double w = 0;
  for (const LegendEntry& e : entries) w = std::max(w, TextWidth(e.name, TickFont(o)));
  return {static_cast<int>(std::ceil(w)) + 46,
          static_cast<int>(std::ceil(LineHeight(o) * entries.size())) + 10};
}

constexpr int kColorbarWidth = 16;
// The colour bar with its tick labels and its rotated label.
int ColorbarBlockWidth(const PlotOptions& o) {
  return kColorbarWidth + 8 + static_cast<int>(TextWidth("0.000", TickFont(o))) + 8 +
         static_cast<int>(1.6 * TickFont(o));
}

// The plot area, legend and colour bar boxes: the legend and the colour bar stand to the right of
// the area, so that no curve is ever hidden by them.
void Place(const PlotOptions& o, cv::Size legend, bool colorbar, PlotFrame* f) {
  const int top = o.title.empty() ? 16 : static_cast<int>(2.6 * TickFont(o)) + 8;
  const int bottom = static_cast<int>(o.x_label.empty() ? 2.4 * TickFont(o) : 4.2 * TickFont(o));
  int right = 20;
  const int cb = colorbar ? ColorbarBlockWidth(o) : 0;
  if (colorbar) right += kLegendGap + cb;
  if (legend.width > 0) right += kLegendGap + legend.width;
  // A legend wider than half the figure wraps nothing: it is clipped at the edge instead of
  // squeezing the data to nothing (long names should be shortened by the caller).
  right = std::min(right, o.width_px / 2);
  // The y label, then tick labels of up to "-0.0000".
  const int left = std::max(
      kLeftMargin,
      static_cast<int>(std::ceil(12 + 1.6 * TickFont(o) + TextWidth("-0.0000", TickFont(o)))));
  f->area = cv::Rect(left, top, std::max(10, o.width_px - left - right),
                     std::max(10, o.height_px - top - bottom));
  int x = f->area.br().x + kLegendGap;
  f->colorbar = cv::Rect();
  if (colorbar) {
    f->colorbar = cv::Rect(x, f->area.y, kColorbarWidth, f->area.height);
    x += cb + kLegendGap;
  }
  f->legend = legend.width > 0 ? cv::Rect(x, f->area.y, legend.width, legend.height) : cv::Rect();
}

// cairo to bytes.
cairo_status_t AppendBytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void CheckCairo(cairo_status_t status, const char* what) {
  if (status != CAIRO_STATUS_SUCCESS) {
    throw Error(ErrorCode::kIo,
                std::string("cairo: ") + what + ": " + cairo_status_to_string(status));
  }
}

// Runs `draw` on a surface of the format and returns its bytes; for kPng with `mat` also the
// pixels as a CV_8UC3 image.
std::string Paint(const PlotOptions& o, PlotFormat format,
                  const std::function<void(cairo_t*)>& draw, cv::Mat* mat) {
  std::string bytes;
  cairo_surface_t* surface = nullptr;
  switch (format) {
    case PlotFormat::kPng:
      surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, o.width_px, o.height_px);
      break;
    case PlotFormat::kSvg:
      surface = cairo_svg_surface_create_for_stream(
          AppendBytes, &bytes, o.width_px * kPointsPerPixel, o.height_px * kPointsPerPixel);
      break;
    case PlotFormat::kPdf:
      surface = cairo_pdf_surface_create_for_stream(
          AppendBytes, &bytes, o.width_px * kPointsPerPixel, o.height_px * kPointsPerPixel);
      break;
  }
  std::unique_ptr<cairo_surface_t, void (*)(cairo_surface_t*)> s(surface, cairo_surface_destroy);
  CheckCairo(cairo_surface_status(surface), "cannot create the surface");
  {
    std::unique_ptr<cairo_t, void (*)(cairo_t*)> cr(cairo_create(surface), cairo_destroy);
    if (format != PlotFormat::kPng) cairo_scale(cr.get(), kPointsPerPixel, kPointsPerPixel);
    draw(cr.get());
    CheckCairo(cairo_status(cr.get()), "drawing failed");
  }
  if (format == PlotFormat::kPng) {
    cairo_surface_flush(surface);
    if (mat != nullptr) {
      const cv::Mat bgra(o.height_px, o.width_px, CV_8UC4, cairo_image_surface_get_data(surface),
                         cairo_image_surface_get_stride(surface));
      cv::cvtColor(bgra, *mat, cv::COLOR_BGRA2BGR);
    }
    CheckCairo(cairo_surface_write_to_png_stream(surface, AppendBytes, &bytes), "PNG encoding");
  }
  cairo_surface_finish(surface);
  CheckCairo(cairo_surface_status(surface), "cannot finish the surface");
  return bytes;
}

void SetColor(cairo_t* cr, const cv::Scalar& bgr, double alpha = 1.0) {
  cairo_set_source_rgba(cr, bgr[2] / 255.0, bgr[1] / 255.0, bgr[0] / 255.0, alpha);
}

void SetDash(cairo_t* cr, int style, double width) {
  if (style == HorizontalLine::kDashed) {
    const double d[] = {6.0 * std::max(1.0, width / 2), 4.0 * std::max(1.0, width / 2)};
    cairo_set_dash(cr, d, 2, 0);
  } else if (style == HorizontalLine::kDotted) {
    const double d[] = {1.5, 3.5};
    cairo_set_dash(cr, d, 2, 0);
  } else {
    cairo_set_dash(cr, nullptr, 0, 0);
  }
}

void Font(cairo_t* cr, double size, bool bold = false) {
  cairo_select_font_face(cr, kFace, CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

// Text with its anchor: ax, ay in {0, 0.5, 1} of its width / of its cap height.
void Text(cairo_t* cr, const std::string& text, double x, double y, double ax, double ay) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  const double cap = fe.ascent * 0.72;
  cairo_move_to(cr, x - ax * e.x_advance, y + ay * cap);  // ay 0: y is the baseline
  cairo_show_text(cr, text.c_str());
}

// Background, grid, box, ticks, tick labels, axis labels and title.
void DrawFrame(cairo_t* cr, const PlotFrame& f, const PlotOptions& o,
               const std::vector<Tick>& x_ticks, const std::vector<Tick>& y_ticks, bool x_grid) {
  SetColor(cr, o.background);
  cairo_paint(cr);
  const cv::Rect& a = f.area;
  const double fs = TickFont(o);
  cairo_set_line_width(cr, 1.0);
  Font(cr, fs);
  for (const Tick& t : y_ticks) {
    const double y = std::round(f.ToPixel(f.x_min, t.value).y) + 0.5;
    if (y < a.y - 1 || y > a.br().y + 1) continue;
    SetColor(cr, kGrid);
    cairo_move_to(cr, a.x, y);
    cairo_line_to(cr, a.br().x, y);
    cairo_stroke(cr);
    SetColor(cr, kInk);
    cairo_move_to(cr, a.x - 5, y);
    cairo_line_to(cr, a.x, y);
    cairo_stroke(cr);
    Text(cr, t.label, a.x - 8, y, 1.0, 0.5);
  }
  for (const Tick& t : x_ticks) {
    const double x = std::round(f.ToPixel(t.value, f.y_min).x) + 0.5;
    if (x < a.x - 1 || x > a.br().x + 1) continue;
    if (x_grid) {
      SetColor(cr, kGrid);
      cairo_move_to(cr, x, a.y);
      cairo_line_to(cr, x, a.br().y);
      cairo_stroke(cr);
    }
    SetColor(cr, kInk);
    cairo_move_to(cr, x, a.br().y);
    cairo_line_to(cr, x, a.br().y + 5);
    cairo_stroke(cr);
    Text(cr, t.label, x, a.br().y + 8 + fs * 0.75, 0.5, 0.0);
  }
  SetColor(cr, kInk);
  if (!o.title.empty()) {
    // A title wider than the figure is set smaller instead of being cut at both edges.
    Font(cr, 1.2 * fs, true);
    cairo_text_extents_t e;
    cairo_text_extents(cr, o.title.c_str(), &e);
    const double room = o.width_px - 16.0;
    if (e.x_advance > room) Font(cr, 1.2 * fs * room / e.x_advance, true);
    Text(cr, o.title, o.width_px / 2.0, 8 + 1.2 * fs, 0.5, 0.0);
  }
  Font(cr, 1.1 * fs);
  if (!o.x_label.empty()) Text(cr, o.x_label, a.x + a.width / 2.0, a.br().y + 3.6 * fs, 0.5, 0.0);
  if (!o.y_label.empty()) {
    cairo_save(cr);
    cairo_translate(cr, 6 + 1.1 * fs, a.y + a.height / 2.0);
    cairo_rotate(cr, -M_PI / 2);
    Text(cr, o.y_label, 0, 0, 0.5, 0.0);
    cairo_restore(cr);
  }
}

void DrawBox(cairo_t* cr, const cv::Rect& a) {
  SetColor(cr, kInk);
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, a.x + 0.5, a.y + 0.5, a.width - 1, a.height - 1);
  cairo_stroke(cr);
}

void DrawLegend(cairo_t* cr, const PlotFrame& f, const PlotOptions& o,
                const std::vector<LegendEntry>& entries) {
  if (f.legend.area() == 0) return;
  const cv::Rect& box = f.legend;
  SetColor(cr, o.background);
  cairo_rectangle(cr, box.x + 0.5, box.y + 0.5, box.width - 1, box.height - 1);
  cairo_fill_preserve(cr);
  SetColor(cr, cv::Scalar(170, 170, 170));
  cairo_set_line_width(cr, 1.0);
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_stroke(cr);
  Font(cr, TickFont(o));
  const double lh = LineHeight(o);
  for (size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double cy = box.y + 5 + lh * (i + 0.5);
    const double x0 = box.x + 8, x1 = box.x + 34;
    switch (e.kind) {
      case LegendEntry::kBox:
      case LegendEntry::kBand:
        SetColor(cr, e.color, e.kind == LegendEntry::kBand ? 0.3 : 1.0);
        cairo_rectangle(cr, x0, cy - 5, x1 - x0, 10);
        cairo_fill(cr);
        break;
      default:
        SetColor(cr, e.color);
        cairo_set_line_width(cr, 2.0);
        SetDash(cr,
                e.kind == LegendEntry::kDashed   ? HorizontalLine::kDashed
                : e.kind == LegendEntry::kDotted ? HorizontalLine::kDotted
                                                 : HorizontalLine::kSolid,
                2.0);
        cairo_move_to(cr, x0, cy);
        cairo_line_to(cr, x1, cy);
        cairo_stroke(cr);
        cairo_set_dash(cr, nullptr, 0, 0);
    }
    SetColor(cr, kInk);
    Text(cr, e.name, box.x + 40, cy, 0.0, 0.5);
  }
}

void DrawColorbar(cairo_t* cr, const PlotFrame& f, const PlotOptions& o, double lo, double hi) {
  if (f.colorbar.area() == 0) return;
  const cv::Rect& b = f.colorbar;
  for (int i = 0; i < b.height; ++i) {
    SetColor(cr, Viridis(1.0 - static_cast<double>(i) / std::max(1, b.height - 1)));
    cairo_rectangle(cr, b.x, b.y + i, b.width, 1.2);
    cairo_fill(cr);
  }
  DrawBox(cr, b);
  Font(cr, TickFont(o));
  SetColor(cr, kInk);
  double tick_right = b.br().x;
  for (const Tick& t : MakeTicks(lo, hi, 5)) {
    if (t.value < lo - 1e-12 || t.value > hi + 1e-12) continue;
    const double y = b.br().y - (t.value - lo) / std::max(1e-300, hi - lo) * (b.height - 1);
    cairo_move_to(cr, b.br().x, y);
    cairo_line_to(cr, b.br().x + 4, y);
    cairo_stroke(cr);
    Text(cr, t.label, b.br().x + 7, y, 0.0, 0.5);
    tick_right = std::max(tick_right, b.br().x + 7 + TextWidth(t.label, TickFont(o)));
  }
  if (!o.colorbar_label.empty()) {
    cairo_save(cr);
    cairo_translate(cr, tick_right + 6 + 1.1 * TickFont(o), b.y + b.height / 2.0);
    cairo_rotate(cr, -M_PI / 2);
    Font(cr, 1.1 * TickFont(o));
    Text(cr, o.colorbar_label, 0, 0, 0.5, 0.0);
    cairo_restore(cr);
  }
}

void ClipToArea(cairo_t* cr, const cv::Rect& a) {
  cairo_rectangle(cr, a.x, a.y, a.width, a.height);
  cairo_clip(cr);
}

}  // namespace

// Draws the three plot kinds (a friend of each).
class PlotPainter {
 public:
  static std::vector<LegendEntry> Legend(const LinePlot& p) {
    std::vector<LegendEntry> out;
    for (size_t k = 0; k < p.series_.size(); ++k) {
      const LineSeries& s = p.series_[k];
      if (s.name.empty()) continue;
      out.push_back({s.name, s.values.empty() ? ColorOf(s.color, k) : Viridis(0.6),
                     s.dashed ? LegendEntry::kDashed : LegendEntry::kLine});
    }
    for (size_t k = 0; k < p.lines_.size(); ++k) {
      const HorizontalLine& l = p.lines_[k];
      if (l.name.empty()) continue;
      out.push_back({l.name, ColorOf(l.color, k),
                     l.style == HorizontalLine::kDashed   ? LegendEntry::kDashed
                     : l.style == HorizontalLine::kDotted ? LegendEntry::kDotted
                                                          : LegendEntry::kLine});
    }
    for (size_t k = 0; k < p.bands_.size(); ++k) {
      if (!p.bands_[k].name.empty()) {
        out.push_back({p.bands_[k].name, ColorOf(p.bands_[k].color, k), LegendEntry::kBand});
      }
    }
    return out;
  }
  static bool HasValues(const LinePlot& p, double* lo, double* hi) {
    Range r;
    for (const LineSeries& s : p.series_) {
      for (double v : s.values) r.Add(v);
    }
    if (r.Empty()) return false;
    if (r.lo >= 0) r.lo = 0;
    if (r.hi <= r.lo) r.hi = r.lo + 1;
    *lo = r.lo;
    *hi = r.hi;
    return true;
  }

  static PlotFrame Layout(const LinePlot& p) {
    const PlotOptions& o = p.options_;
    CheckSize(o);
    PlotFrame f;
    double clo, chi;
    Place(o, LegendSize(o, Legend(p)), HasValues(p, &clo, &chi), &f);
    Range xr, yr;
    for (const LineSeries& s : p.series_) {
      for (size_t i = 0; i < s.x.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        xr.Add(s.x[i]);
        yr.Add(s.y[i]);
      }
    }
    if (!yr.Empty()) {
      for (const HorizontalLine& l : p.lines_) yr.Add(l.y);
      for (const HorizontalBand& b : p.bands_) {
        yr.Add(b.lo);
        yr.Add(b.hi);
      }
    }
    Pad(&xr, 0.03);
    if (o.equal_axes) {
      Pad(&yr, 0.05);
      // One data unit per the same number of pixels on both axes: widen the range that needs
      // fewer pixels per unit, keeping it centred. (ToPixel spans width - 1 and height - 1.)
      const double w = f.area.width - 1, h = f.area.height - 1;
      const double upp = std::max((xr.hi - xr.lo) / w, (yr.hi - yr.lo) / h);
      const double xc = 0.5 * (xr.lo + xr.hi), yc = 0.5 * (yr.lo + yr.hi);
      xr.lo = xc - 0.5 * upp * w;
      xr.hi = xc + 0.5 * upp * w;
      yr.lo = yc - 0.5 * upp * h;
      yr.hi = yc + 0.5 * upp * h;
    } else {
      RoundOutToTicks(&xr, 8);
      yr = YRange(yr, o.y_from_zero, 6);
    }
    f.x_min = xr.lo;
    f.x_max = xr.hi;
    f.y_min = yr.lo;
    f.y_max = yr.hi;
    return f;
  }

  static void Draw(const LinePlot& p, cairo_t* cr) {
    const PlotOptions& o = p.options_;
    const PlotFrame f = Layout(p);
    DrawFrame(cr, f, o, MakeTicks(f.x_min, f.x_max, 8), MakeTicks(f.y_min, f.y_max, 6), true);
    double clo = 0, chi = 1;
    const bool colored = HasValues(p, &clo, &chi);
    cairo_save(cr);
    ClipToArea(cr, f.area);
    const auto px = [&](double x, double y) { return f.ToPixel(x, y); };
    for (size_t k = 0; k < p.bands_.size(); ++k) {
      const HorizontalBand& b = p.bands_[k];
      if (!std::isfinite(b.lo) || !std::isfinite(b.hi)) continue;  // a legend key only
      SetColor(cr, ColorOf(b.color, k), b.alpha);
      const cv::Point2d a = px(f.x_min, std::max(b.lo, b.hi)),
                        c = px(f.x_max, std::min(b.lo, b.hi));
      cairo_rectangle(cr, f.area.x, a.y, f.area.width, c.y - a.y);
      cairo_fill(cr);
    }
    for (size_t k = 0; k < p.lines_.size(); ++k) {
      const HorizontalLine& l = p.lines_[k];
      if (!std::isfinite(l.y)) continue;  // a legend key only
      SetColor(cr, ColorOf(l.color, k));
      cairo_set_line_width(cr, 1.5);
      SetDash(cr, l.style, 1.5);
      const double y = px(0, l.y).y;
      cairo_move_to(cr, f.area.x, y);
      cairo_line_to(cr, f.area.br().x, y);
      cairo_stroke(cr);
    }
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (size_t k = 0; k < p.series_.size(); ++k) {
      const LineSeries& s = p.series_[k];
      const cv::Scalar color = ColorOf(s.color, k);
      const double width = std::max(1, s.thickness_px);
      cairo_set_line_width(cr, width);
      SetDash(cr, s.dashed ? HorizontalLine::kDashed : HorizontalLine::kSolid, width);
      const bool by_value = colored && s.values.size() == s.x.size();
      bool open = false;
      for (size_t i = 0; i < s.x.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
          if (open && !by_value) cairo_stroke(cr);
          open = false;
          continue;
        }
        const cv::Point2d q = px(s.x[i], s.y[i]);
        if (by_value) {
          // Each step in the colour of its mean value.
          if (open) {
            const double v = 0.5 * (s.values[i] + s.values[i - 1]);
            SetColor(cr, Viridis((v - clo) / (chi - clo)));
            const cv::Point2d prev = px(s.x[i - 1], s.y[i - 1]);
            cairo_move_to(cr, prev.x, prev.y);
            cairo_line_to(cr, q.x, q.y);
            cairo_stroke(cr);
          }
        } else if (!open) {
          SetColor(cr, color);
          cairo_move_to(cr, q.x, q.y);
        } else {
          cairo_line_to(cr, q.x, q.y);
        }
        const bool lone = !open && (i + 1 >= s.x.size() || !std::isfinite(s.y[i + 1]) ||
                                    !std::isfinite(s.x[i + 1]));
        open = true;
        if (lone || s.markers) {
          if (!by_value) cairo_stroke(cr);
          SetColor(cr, by_value ? Viridis((s.values[i] - clo) / (chi - clo)) : color);
          cairo_new_sub_path(cr);
          cairo_arc(cr, q.x, q.y, lone ? width : width + 2, 0, 2 * M_PI);
          if (lone) {
            cairo_fill(cr);
          } else {
            cairo_set_line_width(cr, 1.0);
            cairo_stroke(cr);
            cairo_set_line_width(cr, width);
          }
          if (!by_value) cairo_move_to(cr, q.x, q.y);
        }
      }
      if (open && !by_value) cairo_stroke(cr);
    }
    cairo_restore(cr);
    DrawBox(cr, f.area);
    DrawColorbar(cr, f, o, clo, chi);
    DrawLegend(cr, f, o, Legend(p));
  }

  static std::vector<LegendEntry> Legend(const BarChart& c) {
    std::vector<LegendEntry> out;
    for (size_t k = 0; k < c.series_.size(); ++k) {
      if (!c.series_[k].name.empty()) {
        out.push_back({c.series_[k].name, ColorOf(c.series_[k].color, k), LegendEntry::kBox});
      }
    }
    // The top of a stack first, as the bars read.
    if (c.stacked_) std::reverse(out.begin(), out.end());
    return out;
  }

  static PlotFrame Layout(const BarChart& c) {
    const PlotOptions& o = c.options_;
    CheckSize(o);
    PlotFrame f;
    Place(o, LegendSize(o, Legend(c)), false, &f);
    f.x_min = 0.0;
    f.x_max = std::max<double>(1.0, static_cast<double>(c.categories_.size()));
    Range yr;
    yr.Add(0.0);
    for (size_t k = 0; k < c.categories_.size(); ++k) {
      double sum = 0.0;
      for (const BarSeries& s : c.series_) {
        if (!std::isfinite(s.values[k])) continue;
        if (c.stacked_) {
          sum += s.values[k];
        } else {
          yr.Add(s.values[k]);
        }
      }
      if (c.stacked_) yr.Add(sum);
    }
    if (yr.hi - yr.lo <= 0) yr.hi = 1.0;
    const double m = 0.05 * (yr.hi - yr.lo);
    if (yr.hi > 0) yr.hi += m;
    if (yr.lo < 0) yr.lo -= m;
    RoundOutToTicks(&yr, 6);
    f.y_min = yr.lo;
    f.y_max = yr.hi;
    return f;
  }

  static void Draw(const BarChart& c, cairo_t* cr) {
    const PlotFrame f = Layout(c);
    std::vector<Tick> x_ticks;
    for (size_t k = 0; k < c.categories_.size(); ++k) {
      x_ticks.push_back(Tick{static_cast<double>(k) + 0.5, c.categories_[k]});
    }
    DrawFrame(cr, f, c.options_, x_ticks, MakeTicks(f.y_min, f.y_max, 6), false);
    const size_t m = std::max<size_t>(1, c.series_.size());
    for (size_t k = 0; k < c.categories_.size(); ++k) {
      double base = 0.0;
      for (size_t i = 0; i < c.series_.size(); ++i) {
        const double v = c.series_[i].values[k];
        if (!std::isfinite(v)) continue;
        double x0, x1, y0, y1;
        if (c.stacked_) {
          x0 = k + 0.2;
          x1 = k + 0.8;
          y0 = base;
          y1 = base + v;
          base = y1;
        } else {
          const double w = 0.8 / static_cast<double>(m);
          x0 = k + 0.1 + i * w;
          x1 = x0 + w;
          y0 = 0.0;
          y1 = v;
        }
        const cv::Point2d a = f.ToPixel(x0, std::max(y0, y1)), b = f.ToPixel(x1, std::min(y0, y1));
        const cv::Scalar color = ColorOf(c.series_[i].color, i);
        SetColor(cr, color);
        cairo_rectangle(cr, std::round(a.x), std::round(a.y), std::round(b.x) - std::round(a.x),
                        std::round(b.y) - std::round(a.y));
        cairo_fill(cr);
      }
    }
    if (f.y_min < 0) {
      SetColor(cr, kInk);
      const double y = f.ToPixel(0, 0).y;
      cairo_move_to(cr, f.area.x, y);
      cairo_line_to(cr, f.area.br().x, y);
      cairo_stroke(cr);
    }
    DrawBox(cr, f.area);
    DrawLegend(cr, f, c.options_, Legend(c));
  }

  static PlotFrame Layout(const BoxPlot& b) {
    const PlotOptions& o = b.options_;
    CheckSize(o);
    PlotFrame f;
    Place(o, {0, 0}, false, &f);
    f.x_min = 0.0;
    f.x_max = std::max<double>(1.0, static_cast<double>(b.groups_.size()));
    Range yr;
    for (const BoxGroup& g : b.groups_) {
      for (double v : g.values) yr.Add(v);
    }
    const Range r = YRange(yr, o.y_from_zero, 6);
    f.y_min = r.lo;
    f.y_max = r.hi;
    return f;
  }

  static void Draw(const BoxPlot& b, cairo_t* cr) {
    const PlotFrame f = Layout(b);
    std::vector<Tick> x_ticks;
    for (size_t k = 0; k < b.groups_.size(); ++k) {
      x_ticks.push_back(Tick{static_cast<double>(k) + 0.5, b.groups_[k].name});
    }
    DrawFrame(cr, f, b.options_, x_ticks, MakeTicks(f.y_min, f.y_max, 6), false);
    cairo_save(cr);
    ClipToArea(cr, f.area);
    for (size_t k = 0; k < b.groups_.size(); ++k) {
      const BoxGroup& g = b.groups_[k];
      const BoxStats s = ComputeBoxStats(g.values);
      if (s.count == 0) continue;
      const cv::Scalar color = ColorOf(g.color, k);
      const auto p = [&](double x, double y) { return f.ToPixel(k + x, y); };
      const cv::Point2d q1 = p(0.25, s.q1), q3 = p(0.75, s.q3);
      SetColor(cr, color, 0.25);
      cairo_rectangle(cr, q1.x, q3.y, q3.x - q1.x, q1.y - q3.y);
      cairo_fill_preserve(cr);
      SetColor(cr, color);
      cairo_set_line_width(cr, 1.5);
      cairo_stroke(cr);
      for (const auto& [from, to] :
           {std::pair<double, double>{s.q1, s.whisker_lo}, {s.q3, s.whisker_hi}}) {
        const cv::Point2d a = p(0.5, from), c = p(0.5, to);
        cairo_move_to(cr, a.x, a.y);
        cairo_line_to(cr, c.x, c.y);
        cairo_move_to(cr, p(0.38, to).x, c.y);
        cairo_line_to(cr, p(0.62, to).x, c.y);
        cairo_stroke(cr);
      }
      cairo_set_line_width(cr, 2.5);
      const cv::Point2d m0 = p(0.25, s.median), m1 = p(0.75, s.median);
      cairo_move_to(cr, m0.x, m0.y);
      cairo_line_to(cr, m1.x, m1.y);
      cairo_stroke(cr);
      // Every value, spread a little in x (deterministically) so that equal ones stay visible.
      size_t i = 0;
      for (double v : g.values) {
        if (!std::isfinite(v)) continue;
        const double jitter = 0.5 + 0.18 * std::sin(1.7 * static_cast<double>(i++));
        const cv::Point2d d = p(jitter, v);
        const bool outlier = v < s.whisker_lo || v > s.whisker_hi;
        SetColor(cr, outlier ? cv::Scalar(40, 40, 200) : kInk, 0.8);
        cairo_arc(cr, d.x, d.y, outlier ? 3.5 : 2.5, 0, 2 * M_PI);
        cairo_fill(cr);
      }
    }
    cairo_restore(cr);
    DrawBox(cr, f.area);
  }

  template <class P>
  static std::string Encode(const P& p, PlotFormat format, cv::Mat* mat) {
    return Paint(
        p.options_, format, [&](cairo_t* cr) { Draw(p, cr); }, mat);
  }
};

PlotFormat ParsePlotFormat(const std::string& name) {
  if (name == "png") return PlotFormat::kPng;
  if (name == "svg") return PlotFormat::kSvg;
  if (name == "pdf") return PlotFormat::kPdf;
  throw Error(ErrorCode::kConfig, "plot format '" + name + "': expected png, svg or pdf");
}

const char* PlotFormatExtension(PlotFormat format) {
  switch (format) {
    case PlotFormat::kSvg:
      return "svg";
    case PlotFormat::kPdf:
      return "pdf";
    default:
      return "png";
  }
}

cv::Scalar PlotColor(size_t index) {
  // Tableau 10, BGR.
  static const cv::Scalar kColors[] = {
      {180, 119, 31}, {14, 127, 255},  {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return kColors[index % 10];
}

cv::Scalar Viridis(double t) {
  // matplotlib's viridis at 0, 0.125, ..., 1 (RGB), linearly interpolated.
  static const double kStops[9][3] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},
                                      {44, 113, 142}, {33, 144, 141}, {39, 173, 129},
                                      {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0) * 8.0;
  const int i = std::min(7, static_cast<int>(t));
  const double u = t - i;
  double rgb[3];
  for (int c = 0; c < 3; ++c) rgb[c] = kStops[i][c] + u * (kStops[i + 1][c] - kStops[i][c]);
  return cv::Scalar(rgb[2], rgb[1], rgb[0]);
}

BoxStats ComputeBoxStats(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  BoxStats s{NAN, NAN, NAN, NAN, NAN, v.size()};
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto q = [&](double p) {
    const double rank = p * static_cast<double>(v.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(rank));
    const size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  s.q1 = q(0.25);
  s.median = q(0.5);
  s.q3 = q(0.75);
  const double iqr = s.q3 - s.q1;
  s.whisker_lo = s.q1;
  s.whisker_hi = s.q3;
  for (double x : v) {
    if (x >= s.q1 - 1.5 * iqr) s.whisker_lo = std::min(s.whisker_lo, x);
    if (x <= s.q3 + 1.5 * iqr) s.whisker_hi = std::max(s.whisker_hi, x);
  }
  return s;
}

cv::Point2d PlotFrame::ToPixel(double x, double y) const {
  const double u = (x - x_min) / (x_max - x_min);
  const double v = (y - y_min) / (y_max - y_min);
  return cv::Point2d(area.x + u * (area.width - 1), area.y + (1.0 - v) * (area.height - 1));
}

LinePlot::LinePlot(PlotOptions options) : options_(std::move(options)) {}

void LinePlot::AddSeries(LineSeries series) {
  if (series.x.size() != series.y.size()) {
    throw Error(ErrorCode::kInternal,
                "plot series '" + series.name + "': " + std::to_string(series.x.size()) +
                    " x values but " + std::to_string(series.y.size()) + " y values");
  }
  if (!series.values.empty() && series.values.size() != series.x.size()) {
    throw Error(ErrorCode::kInternal,
                "plot series '" + series.name + "': " + std::to_string(series.values.size()) +
                    " colour values for " + std::to_string(series.x.size()) + " points");
  }
  series_.push_back(std::move(series));
}

void LinePlot::AddLine(HorizontalLine line) { lines_.push_back(std::move(line)); }
void LinePlot::AddBand(HorizontalBand band) { bands_.push_back(std::move(band)); }

PlotFrame LinePlot::Layout() const { return PlotPainter::Layout(*this); }

cv::Mat LinePlot::Render() const {
  cv::Mat img;
  PlotPainter::Encode(*this, PlotFormat::kPng, &img);
  return img;
}

std::string LinePlot::Encode(PlotFormat format) const {
  return PlotPainter::Encode(*this, format, nullptr);
}

BarChart::BarChart(std::vector<std::string> categories, bool stacked, PlotOptions options)
    : categories_(std::move(categories)), stacked_(stacked), options_(std::move(options)) {}

void BarChart::AddSeries(BarSeries series) {
  if (series.values.size() != categories_.size()) {
    throw Error(ErrorCode::kInternal,
                "bar series '" + series.name + "': " + std::to_string(series.values.size()) +
                    " values for " + std::to_string(categories_.size()) + " categories");
  }
  if (stacked_) {
    for (double v : series.values) {
      if (v < 0) {
        throw Error(ErrorCode::kInternal,
                    "bar series '" + series.name + "': stacked bars need values >= 0");
      }
    }
  }
  series_.push_back(std::move(series));
}

PlotFrame BarChart::Layout() const { return PlotPainter::Layout(*this); }

cv::Mat BarChart::Render() const {
  cv::Mat img;
  PlotPainter::Encode(*this, PlotFormat::kPng, &img);
  return img;
}

std::string BarChart::Encode(PlotFormat format) const {
  return PlotPainter::Encode(*this, format, nullptr);
}

BoxPlot::BoxPlot(PlotOptions options) : options_(std::move(options)) {}
void BoxPlot::AddGroup(BoxGroup group) { groups_.push_back(std::move(group)); }
PlotFrame BoxPlot::Layout() const { return PlotPainter::Layout(*this); }

cv::Mat BoxPlot::Render() const {
  cv::Mat img;
  PlotPainter::Encode(*this, PlotFormat::kPng, &img);
  return img;
}

std::string BoxPlot::Encode(PlotFormat format) const {
  return PlotPainter::Encode(*this, format, nullptr);
}

std::vector<uint8_t> EncodePng(const cv::Mat& image) {
  std::vector<uint8_t> png;
  bool ok = false;
  try {
    ok = !image.empty() && cv::imencode(".png", image, png);
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::kIo, std::string("PNG encoding failed: ") + e.what());
  }
  if (!ok) {
    throw Error(ErrorCode::kIo, "PNG encoding failed (image " + std::to_string(image.cols) + "x" +
                                    std::to_string(image.rows) + ", type " +
                                    std::to_string(image.type()) + "): expected 8-bit 1/3/4 ch");
  }
  return png;
}

void WritePng(const std::string& path, const cv::Mat& image) {
  const std::vector<uint8_t> png = EncodePng(image);
  WriteFileAtomic(path, std::string(png.begin(), png.end()));
}

}  // namespace stereobench
