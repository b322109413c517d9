// Plots drawn with cairo (reports/ only; the core library does not link it): one drawing gives a
// PNG, an SVG or a PDF (PlotFormat), with real fonts (the "sans" face, DejaVu Sans on Debian).
// Line plots with axes, ticks, labels and a legend outside the data (trajectories top-down with
// equal axis scaling, optionally coloured by a per-point value with a colour bar, as evo's
// trajectory plots; error over time with mean / median lines and a mean +- std band, as evo's APE
// plot; counts per frame), grouped or stacked bar charts (time per stage) and box plots (a metric
// over sequences and repeats). Render() gives the PNG drawing as a cv::Mat.
//
// Example, a top-down trajectory plot:
//   PlotOptions o;
//   o.title = "Trajectories (top-down)"; o.x_label = "x [m]"; o.y_label = "y [m]";
//   o.equal_axes = true;
//   LinePlot plot(o);
//   plot.AddSeries({"ground truth", gt_x, gt_y});
//   plot.AddSeries({"proposed", est_x, est_y});
//   WritePng(out_dir + "/trajectories.png", plot.Render());
#ifndef STEREOBENCH_REPORTS_PLOT_H_
#define STEREOBENCH_REPORTS_PLOT_H_

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace stereobench {

enum class PlotFormat { kPng, kSvg, kPdf };
// "png", "svg" or "pdf"; throws Error(kConfig) naming the accepted names otherwise.
PlotFormat ParsePlotFormat(const std::string& name);
const char* PlotFormatExtension(PlotFormat format);  // "png", "svg", "pdf"
// Vector output (SVG, PDF) is this many points per pixel of PlotOptions' size: 800 x 500 px is
// 480 x 300 pt (6.7 x 4.2 in), tick labels 9.9 pt at that size.
inline constexpr double kPointsPerPixel = 0.6;

struct PlotOptions {
  int width_px = 800;   // image width, px, >= 200
  int height_px = 500;  // image height, px, >= 150
  std::string title;    // drawn centred above the plot area; "" for none
  std::string x_label;  // with units, e.g. "t [s]"
  std::string y_label;  // with units, e.g. "ATE [m]"
  // Same metres per pixel on both axes (top-down trajectories); the shorter range is widened.
  bool equal_axes = false;
  bool legend = true;        // a legend to the right of the plot area, outside the data
  bool y_from_zero = false;  // the y axis starts at 0 (counts, errors; data below 0 widens it)
  // Tick label size: 30 px per unit (16.5 px); labels 1.1x, title 1.2x. At 800 px wide, placed
  // in a paper at \linewidth (345 pt), tick labels read 7.1 pt.
  double font_scale = 0.55;
  cv::Scalar background{255, 255, 255};  // BGR
  // Series with per-point values (LineSeries::values) are coloured by them (viridis), with a
  // colour bar labelled this to the right of the plot area.
  std::string colorbar_label;
};

// The colour that series number `index` gets when it names none (Tableau 10, BGR).
cv::Scalar PlotColor(size_t index);

struct LineSeries {
  std::string name;       // legend entry
  std::vector<double> x;  // same length as y; non-finite values break the line
  std::vector<double> y;
  cv::Scalar color{-1, -1, -1};  // BGR; negative: PlotColor(series index)
  int thickness_px = 2;          // line width, px, >= 1
  bool markers = false;          // a small circle at every point
  bool dashed = false;           // a dashed line (e.g. the ground truth under coloured estimates)
  // One value per point (or empty): the line is coloured by it through the colour map, from the
  // smallest to the largest value of all such series (from 0 when none is negative).
  std::vector<double> values = {};
};

// A horizontal line across the plot (a mean, a median) or a band between two y values (mean +-
// std), drawn under the series; named ones get a legend entry.
struct HorizontalLine {
  std::string name;
  double y = 0.0;
  cv::Scalar color{-1, -1, -1};  // BGR; negative: PlotColor of the line's index among the lines
  enum Style { kSolid, kDashed, kDotted } style = kDashed;
};
struct HorizontalBand {
  std::string name;
  double lo = 0.0, hi = 0.0;
  cv::Scalar color{-1, -1, -1};
  double alpha = 0.18;  // fill opacity
};

// Where the data lands in the image: the plot area and the data ranges it shows.
struct PlotFrame {
  cv::Rect area;      // px, the axes box
  cv::Rect legend;    // px, the legend box (empty when there is none): outside `area`
  cv::Rect colorbar;  // px, the colour bar (empty when there is none): outside `area`
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  // Data coordinates to pixel coordinates (y grows upwards in data, downwards in pixels).
  cv::Point2d ToPixel(double x, double y) const;
};

class LinePlot {
 public:
  explicit LinePlot(PlotOptions options = {});
  // Throws Error(kInternal) when x and y differ in length.
  void AddSeries(LineSeries series);
  void AddLine(HorizontalLine line);
  void AddBand(HorizontalBand band);
  // The frame Render() uses: ranges from the finite data (5 % margin, rounded to ticks), or
  // [0, 1] when there is none.
  PlotFrame Layout() const;
  // A CV_8UC3 image of options.width_px x options.height_px.
  cv::Mat Render() const;
  // The same drawing as PNG, SVG or PDF bytes. Throws Error(kIo) when cairo fails.
  std::string Encode(PlotFormat format) const;

 private:
  friend class PlotPainter;
  PlotOptions options_;
  std::vector<LineSeries> series_;
  std::vector<HorizontalLine> lines_;
  std::vector<HorizontalBand> bands_;
};

struct BarSeries {
  std::string name;              // legend entry (e.g. a pipeline stage)
  std::vector<double> values;    // one per category, >= 0 for stacked charts
  cv::Scalar color{-1, -1, -1};  // BGR; negative: PlotColor(series index)
};

class BarChart {
 public:
  // `categories` label the x axis (e.g. the variants); `stacked` stacks the series of one
  // category (time per stage adding up to time per frame), else they stand side by side.
  BarChart(std::vector<std::string> categories, bool stacked, PlotOptions options = {});
  // Throws Error(kInternal) when the value count differs from the category count.
  void AddSeries(BarSeries series);
  // Bars start at y = 0; x runs 0 .. categories (category k is centred at k + 0.5).
  PlotFrame Layout() const;
  cv::Mat Render() const;
  std::string Encode(PlotFormat format) const;

 private:
  friend class PlotPainter;
  std::vector<std::string> categories_;
  bool stacked_;
  PlotOptions options_;
  std::vector<BarSeries> series_;
};

// Box plots of a metric: one box per group (a variant) over its values (its sequences and
// repeats): the box spans the quartiles (linear interpolation), the line is the median, the
// whiskers reach the farthest value within 1.5 IQR of the box, and every value is drawn as a dot.
struct BoxGroup {
  std::string name;            // the x-axis label
  std::vector<double> values;  // non-finite values are left out
  cv::Scalar color{-1, -1, -1};
};

class BoxPlot {
 public:
  explicit BoxPlot(PlotOptions options = {});
  void AddGroup(BoxGroup group);
  // x runs 0 .. groups (group k centred at k + 0.5).
  PlotFrame Layout() const;
  cv::Mat Render() const;
  std::string Encode(PlotFormat format) const;

 private:
  friend class PlotPainter;
  PlotOptions options_;
  std::vector<BoxGroup> groups_;
};

// Quartiles and whiskers of BoxPlot (finite values only; NaN for none).
struct BoxStats {
  double q1, median, q3, whisker_lo, whisker_hi;
  size_t count;
};
BoxStats ComputeBoxStats(std::vector<double> values);

// The viridis colour (BGR) at t in [0, 1] (clamped).
cv::Scalar Viridis(double t);

// PNG bytes of an 8-bit image; throws Error(kIo) when OpenCV cannot encode it.
std::vector<uint8_t> EncodePng(const cv::Mat& image);
// EncodePng written with WriteFileAtomic; throws Error(kIo) naming the path on failure.
void WritePng(const std::string& path, const cv::Mat& image);

}  // namespace stereobench

#endif  // STEREOBENCH_REPORTS_PLOT_H_
