#include "stereobench/reports/plot.h"

#include "stereobench/error.h"
#include "stereobench/host/atomic_file.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace stereobench {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kGrid(225, 225, 225);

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

cv::Rect PlotArea(const PlotOptions& o) {
  const int left = 78;
  const int right = 20;
  const int top = o.title.empty() ? 16 : 40;
  const int bottom = o.x_label.empty() ? 34 : 58;
  return cv::Rect(left, top, std::max(10, o.width_px - left - right),
                  std::max(10, o.height_px - top - bottom));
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

void PutCentered(cv::Mat& img, const std::string& text, cv::Point center, double scale,
                 int thickness = 1) {
  int baseline = 0;
  const cv::Size s = cv::getTextSize(text, kFont, scale, thickness, &baseline);
  cv::putText(img, text, cv::Point(center.x - s.width / 2, center.y + s.height / 2), kFont, scale,
              kInk, thickness, cv::LINE_AA);
}

// Text rotated 90 degrees counter-clockwise, centred at `center` (the y-axis label).
void PutVertical(cv::Mat& img, const std::string& text, cv::Point center, double scale,
                 const cv::Scalar& background) {
  int baseline = 0;
  const cv::Size s = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat strip(s.height + baseline + 4, s.width + 4, img.type(), background);
  cv::putText(strip, text, cv::Point(2, s.height + 2), kFont, scale, kInk, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect dst(center.x - rotated.cols / 2, center.y - rotated.rows / 2, rotated.cols,
               rotated.rows);
  dst &= cv::Rect(0, 0, img.cols, img.rows);
  if (dst.area() == 0) return;
  rotated(cv::Rect(0, 0, dst.width, dst.height)).copyTo(img(dst));
}

// Background, grid, box, ticks, tick labels, axis labels and title.
void DrawFrame(cv::Mat& img, const PlotFrame& f, const PlotOptions& o,
               const std::vector<Tick>& x_ticks, const std::vector<Tick>& y_ticks, bool x_grid) {
  const double s = o.font_scale;
  const cv::Rect& a = f.area;
  for (const Tick& t : y_ticks) {
    const int y = static_cast<int>(std::lround(f.ToPixel(f.x_min, t.value).y));
    if (y < a.y - 1 || y > a.br().y + 1) continue;
    cv::line(img, cv::Point(a.x, y), cv::Point(a.br().x, y), kGrid, 1);
    cv::line(img, cv::Point(a.x - 5, y), cv::Point(a.x, y), kInk, 1);
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(t.label, kFont, s, 1, &baseline);
    cv::putText(img, t.label, cv::Point(a.x - 8 - ts.width, y + ts.height / 2), kFont, s, kInk, 1,
                cv::LINE_AA);
  }
  for (const Tick& t : x_ticks) {
    const int x = static_cast<int>(std::lround(f.ToPixel(t.value, f.y_min).x));
    if (x < a.x - 1 || x > a.br().x + 1) continue;
    if (x_grid) cv::line(img, cv::Point(x, a.y), cv::Point(x, a.br().y), kGrid, 1);
    cv::line(img, cv::Point(x, a.br().y), cv::Point(x, a.br().y + 5), kInk, 1);
    PutCentered(img, t.label, cv::Point(x, a.br().y + 16), s);
  }
  cv::rectangle(img, a, kInk, 1);
  if (!o.title.empty()) PutCentered(img, o.title, cv::Point(a.x + a.width / 2, 18), 1.3 * s, 1);
  if (!o.x_label.empty()) {
    PutCentered(img, o.x_label, cv::Point(a.x + a.width / 2, a.br().y + 40), 1.1 * s);
  }
  if (!o.y_label.empty()) {
    PutVertical(img, o.y_label, cv::Point(14, a.y + a.height / 2), 1.1 * s, o.background);
  }
}

struct LegendEntry {
  std::string name;
  cv::Scalar color;
  bool filled;  // a box (bars) instead of a line sample
};

void DrawLegend(cv::Mat& img, const cv::Rect& area, const std::vector<LegendEntry>& entries,
                double scale, const cv::Scalar& background) {
  if (entries.empty()) return;
  int width = 0, line_h = 0;
  for (const LegendEntry& e : entries) {
    int baseline = 0;
    const cv::Size s = cv::getTextSize(e.name, kFont, scale, 1, &baseline);
    width = std::max(width, s.width);
    line_h = std::max(line_h, s.height + baseline);
  }
  line_h += 6;
  const int box_w = width + 44, box_h = line_h * static_cast<int>(entries.size()) + 8;
  const cv::Rect box(area.br().x - box_w - 8, area.y + 8, box_w, box_h);
  cv::rectangle(img, box, background, cv::FILLED);
  cv::rectangle(img, box, cv::Scalar(160, 160, 160), 1);
  for (size_t i = 0; i < entries.size(); ++i) {
    const int cy = box.y + 4 + line_h * static_cast<int>(i) + line_h / 2;
    if (entries[i].filled) {
      cv::rectangle(img, cv::Rect(box.x + 8, cy - 5, 22, 10), entries[i].color, cv::FILLED);
    } else {
      cv::line(img, cv::Point(box.x + 8, cy), cv::Point(box.x + 30, cy), entries[i].color, 2,
               cv::LINE_AA);
    }
    cv::putText(img, entries[i].name, cv::Point(box.x + 36, cy + 4), kFont, scale, kInk, 1,
                cv::LINE_AA);
  }
}

}  // namespace

cv::Scalar PlotColor(size_t index) {
  // Tableau 10, BGR.
  static const cv::Scalar kColors[] = {
      {180, 119, 31}, {14, 127, 255},  {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return kColors[index % 10];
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
  series_.push_back(std::move(series));
}

PlotFrame LinePlot::Layout() const {
  CheckSize(options_);
  PlotFrame f;
  f.area = PlotArea(options_);
  Range xr, yr;
  for (const LineSeries& s : series_) {
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xr.Add(s.x[i]);
      yr.Add(s.y[i]);
    }
  }
  if (options_.y_from_zero && !yr.Empty()) yr.Add(0.0);
  Pad(&xr, 0.03);
  Pad(&yr, 0.05);
  if (options_.equal_axes) {
    // One data unit per the same number of pixels on both axes: widen the range that needs
    // fewer pixels per unit, keeping it centred.
    // (ToPixel spans width - 1 and height - 1 pixels.)
    const double w = f.area.width - 1, h = f.area.height - 1;
    const double upp = std::max((xr.hi - xr.lo) / w, (yr.hi - yr.lo) / h);
    const double xc = 0.5 * (xr.lo + xr.hi), yc = 0.5 * (yr.lo + yr.hi);
    xr.lo = xc - 0.5 * upp * w;
    xr.hi = xc + 0.5 * upp * w;
    yr.lo = yc - 0.5 * upp * h;
    yr.hi = yc + 0.5 * upp * h;
  } else {
    RoundOutToTicks(&xr, 8);
    RoundOutToTicks(&yr, 6);
  }
  f.x_min = xr.lo;
  f.x_max = xr.hi;
  f.y_min = yr.lo;
  f.y_max = yr.hi;
  return f;
}

cv::Mat LinePlot::Render() const {
  const PlotFrame f = Layout();
  cv::Mat img(options_.height_px, options_.width_px, CV_8UC3, options_.background);
  DrawFrame(img, f, options_, MakeTicks(f.x_min, f.x_max, 8), MakeTicks(f.y_min, f.y_max, 6),
            /*x_grid=*/true);
  // Series are drawn into the plot area only, so a thick line never paints over the labels.
  cv::Mat area = img(f.area);
  const cv::Point2d offset(f.area.x, f.area.y);
  constexpr int kShift = 4;  // sub-pixel precision for cv::line
  auto fixed = [&](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x - offset.x) * (1 << kShift))),
                     static_cast<int>(std::lround((p.y - offset.y) * (1 << kShift))));
  };
  std::vector<LegendEntry> legend;
  for (size_t k = 0; k < series_.size(); ++k) {
    const LineSeries& s = series_[k];
    const cv::Scalar color = ColorOf(s.color, k);
    const int thickness = std::max(1, s.thickness_px);
    bool have_prev = false;
    cv::Point prev;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        have_prev = false;
        continue;
      }
      const cv::Point p = fixed(f.ToPixel(s.x[i], s.y[i]));
      if (have_prev) cv::line(area, prev, p, color, thickness, cv::LINE_AA, kShift);
      if (s.markers) cv::circle(area, p, (thickness + 2) << kShift, color, 1, cv::LINE_AA, kShift);
      // A lone point still shows.
      if (!have_prev && (i + 1 >= s.x.size() || !std::isfinite(s.y[i + 1]))) {
        cv::circle(area, p, thickness << kShift, color, cv::FILLED, cv::LINE_AA, kShift);
      }
      prev = p;
      have_prev = true;
    }
    if (!s.name.empty()) legend.push_back(LegendEntry{s.name, color, false});
  }
  cv::rectangle(img, f.area, kInk, 1);
  if (options_.legend) DrawLegend(img, f.area, legend, options_.font_scale, options_.background);
  return img;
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

PlotFrame BarChart::Layout() const {
  CheckSize(options_);
  PlotFrame f;
  f.area = PlotArea(options_);
  f.x_min = 0.0;
  f.x_max = std::max<double>(1.0, static_cast<double>(categories_.size()));
  Range yr;
  yr.Add(0.0);
  for (size_t c = 0; c < categories_.size(); ++c) {
    double sum = 0.0;
    for (const BarSeries& s : series_) {
      if (!std::isfinite(s.values[c])) continue;
      if (stacked_) {
        sum += s.values[c];
      } else {
        yr.Add(s.values[c]);
      }
    }
    if (stacked_) yr.Add(sum);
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

cv::Mat BarChart::Render() const {
  const PlotFrame f = Layout();
  cv::Mat img(options_.height_px, options_.width_px, CV_8UC3, options_.background);
  std::vector<Tick> x_ticks;
  for (size_t c = 0; c < categories_.size(); ++c) {
    x_ticks.push_back(Tick{static_cast<double>(c) + 0.5, categories_[c]});
  }
  DrawFrame(img, f, options_, x_ticks, MakeTicks(f.y_min, f.y_max, 6), /*x_grid=*/false);
  const size_t m = std::max<size_t>(1, series_.size());
  auto px = [&](double x, double y) {
    const cv::Point2d p = f.ToPixel(x, y);
    return cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  };
  for (size_t c = 0; c < categories_.size(); ++c) {
    double base = 0.0;
    for (size_t k = 0; k < series_.size(); ++k) {
      const double v = series_[k].values[c];
      if (!std::isfinite(v)) continue;
      double x0, x1, y0, y1;
      if (stacked_) {
        x0 = c + 0.2;
        x1 = c + 0.8;
        y0 = base;
        y1 = base + v;
        base = y1;
      } else {
        const double w = 0.8 / static_cast<double>(m);
        x0 = c + 0.1 + k * w;
        x1 = x0 + w;
        y0 = 0.0;
        y1 = v;
      }
      const cv::Rect bar(px(x0, std::max(y0, y1)), px(x1, std::min(y0, y1)));
      const cv::Scalar color = ColorOf(series_[k].color, k);
      cv::rectangle(img, bar, color, cv::FILLED);
      cv::rectangle(img, bar, color * 0.7, 1);
    }
  }
  if (f.y_min < 0) {
    cv::line(img, px(f.x_min, 0), px(f.x_max, 0), kInk, 1);
  }
  cv::rectangle(img, f.area, kInk, 1);
  std::vector<LegendEntry> legend;
  for (size_t k = 0; k < series_.size(); ++k) {
    if (!series_[k].name.empty()) {
      legend.push_back(LegendEntry{series_[k].name, ColorOf(series_[k].color, k), true});
    }
  }
  if (options_.legend) DrawLegend(img, f.area, legend, options_.font_scale, options_.background);
  return img;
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
