// PNG plots drawn with OpenCV (cv::line / cv::putText into a cv::Mat): line plots with axes,
// ticks, labels and a legend (trajectories top-down with equal axis scaling, error over time,
// counts per frame) and grouped or stacked bar charts (time per stage).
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

struct PlotOptions {
  int width_px = 800;   // image width, px, >= 200
  int height_px = 500;  // image height, px, >= 150
  std::string title;    // drawn centred above the plot area; "" for none
  std::string x_label;  // with units, e.g. "t [s]"
  std::string y_label;  // with units, e.g. "ATE [m]"
  // Same metres per pixel on both axes (top-down trajectories); the shorter range is widened.
  bool equal_axes = false;
  bool legend = true;                    // a legend box in the plot area's top-right corner
  bool y_from_zero = false;              // include y = 0 in the range (counts, errors)
  double font_scale = 0.45;              // cv::putText scale of tick labels; titles are 1.3x
  cv::Scalar background{255, 255, 255};  // BGR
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
};

// Where the data lands in the image: the plot area and the data ranges it shows.
struct PlotFrame {
  cv::Rect area;  // px, the axes box
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  // Data coordinates to pixel coordinates (y grows upwards in data, downwards in pixels).
  cv::Point2d ToPixel(double x, double y) const;
};

class LinePlot {
 public:
  explicit LinePlot(PlotOptions options = {});
  // Throws Error(kInternal) when x and y differ in length.
  void AddSeries(LineSeries series);
  // The frame Render() uses: ranges from the finite data (5 % margin, rounded to ticks), or
  // [0, 1] when there is none.
  PlotFrame Layout() const;
  // A CV_8UC3 image of options.width_px x options.height_px.
  cv::Mat Render() const;

 private:
  PlotOptions options_;
  std::vector<LineSeries> series_;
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

 private:
  std::vector<std::string> categories_;
  bool stacked_;
  PlotOptions options_;
  std::vector<BarSeries> series_;
};

// PNG bytes of an 8-bit image; throws Error(kIo) when OpenCV cannot encode it.
std::vector<uint8_t> EncodePng(const cv::Mat& image);
// EncodePng written with WriteFileAtomic; throws Error(kIo) naming the path on failure.
void WritePng(const std::string& path, const cv::Mat& image);

}  // namespace stereobench

#endif  // STEREOBENCH_REPORTS_PLOT_H_
