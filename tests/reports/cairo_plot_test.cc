// The cairo plots: one drawing in three formats, legends and colour bars outside the data, axes
// from zero for errors and counts, colour by value, box-plot statistics; results.csv units; the
// WebGL viewer's embedded data.
#include "stereobench/error.h"
#include "stereobench/reports/html_page.h"
#include "stereobench/reports/plot.h"
#include "stereobench/reports/results_csv.h"
#include "stereobench/reports/webgl_viewer.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace stereobench {
namespace {

bool Overlaps(const cv::Rect& a, const cv::Rect& b) { return (a & b).area() > 0; }

// Pixels of colour `c` (within `tol` per channel) inside `r`.
int CountColor(const cv::Mat& img, const cv::Rect& r, const cv::Scalar& c, int tol = 12) {
  int n = 0;
  for (int y = std::max(0, r.y); y < std::min(img.rows, r.br().y); ++y) {
    for (int x = std::max(0, r.x); x < std::min(img.cols, r.br().x); ++x) {
      const cv::Vec3b v = img.at<cv::Vec3b>(y, x);
      if (std::abs(v[0] - c[0]) <= tol && std::abs(v[1] - c[1]) <= tol &&
          std::abs(v[2] - c[2]) <= tol) {
        ++n;
      }
    }
  }
  return n;
}

// kim-table1's error plots had titles ("Translation error, Experiment 1 (no alignment beyond the
// common start)") cut at both edges of the figure: a long title is set smaller to fit.
TEST(CairoPlot, ALongTitleFitsTheFigure) {
  PlotOptions o;
  o.title = "Translation error, Experiment 1 (no alignment beyond the common start), and more";
  o.y_from_zero = true;
  LinePlot plot(o);
  plot.AddSeries({"a", {0, 10}, {0, 1}, cv::Scalar(30, 30, 220), 2});
  const cv::Mat img = plot.Render();
  const PlotFrame f = plot.Layout();
  // Dark title pixels above the data area, none in the outermost 4 px columns.
  const cv::Scalar ink(0, 0, 0);
  const int band = std::max(1, f.area.y - 2);
  EXPECT_GT(CountColor(img, cv::Rect(0, 0, img.cols, band), ink, 90), 50);
  EXPECT_EQ(CountColor(img, cv::Rect(0, 0, 4, band), ink, 90), 0);
  EXPECT_EQ(CountColor(img, cv::Rect(img.cols - 4, 0, 4, band), ink, 90), 0);
}

// The Encoder curve of kim-table1 ended under the opaque legend in the plot area's top-right
// corner: the legend now stands beside the area, and a curve through that corner stays visible.
TEST(CairoPlot, LegendStandsOutsideTheDataAndHidesNoCurve) {
  PlotOptions o;
  o.title = "Translation error";
  o.x_label = "t [s]";
  o.y_label = "error [m]";
  o.y_from_zero = true;
  LinePlot plot(o);
  const cv::Scalar red(30, 30, 220), blue(200, 90, 20);
  plot.AddSeries({"a rather long variant name", {0, 10}, {0, 1}, red, 3});  // to the top right
  plot.AddSeries({"flat", {0, 10}, {0.2, 0.2}, blue, 3});
  const PlotFrame f = plot.Layout();
  ASSERT_GT(f.legend.area(), 0);
  EXPECT_FALSE(Overlaps(f.legend, f.area));
  EXPECT_GE(f.legend.x, f.area.br().x);
  EXPECT_LE(f.legend.br().x, o.width_px);
  const cv::Mat img = plot.Render();
  ASSERT_EQ(img.size(), cv::Size(o.width_px, o.height_px));
  // The red line's end at the area's top-right corner is drawn.
  const cv::Point2d end = f.ToPixel(9.8, 0.98);
  EXPECT_GT(CountColor(img, cv::Rect(int(end.x) - 3, int(end.y) - 3, 7, 7), red), 0);
  // The legend holds a sample of each series' colour, and dark text.
  EXPECT_GT(CountColor(img, f.legend, red), 10);
  EXPECT_GT(CountColor(img, f.legend, blue), 10);
  EXPECT_GT(CountColor(img, f.legend, cv::Scalar(40, 40, 40), 60), 20);
}

TEST(CairoPlot, ErrorAndCountAxesStartAtZero) {
  PlotOptions o;
  o.y_from_zero = true;
  LinePlot errors(o);
  errors.AddSeries({"e", {0, 1, 2}, {0.31, 0.52, 1.27}});
  const PlotFrame f = errors.Layout();
  EXPECT_EQ(f.y_min, 0.0);  // not -0.05: the margin goes upwards only
  EXPECT_GE(f.y_max, 1.27);
  // Without y_from_zero the range follows the data.
  LinePlot free_range;
  free_range.AddSeries({"e", {0, 1, 2}, {0.31, 0.52, 1.27}});
  EXPECT_GT(free_range.Layout().y_min, 0.0);
  // Data below zero still shows.
  LinePlot negative(o);
  negative.AddSeries({"e", {0, 1}, {-0.5, 1.0}});
  EXPECT_LE(negative.Layout().y_min, -0.5);
  // Bars and boxes of counts and errors too.
  BarChart bars({"a", "b"}, true, o);
  bars.AddSeries({"detect", {3, 5}});
  EXPECT_EQ(bars.Layout().y_min, 0.0);
  BoxPlot box(o);
  box.AddGroup({"v", {0.8, 0.9, 1.1, 1.0}});
  EXPECT_EQ(box.Layout().y_min, 0.0);
  EXPECT_GE(box.Layout().y_max, 1.1);
}

TEST(CairoPlot, OneDrawingAsPngSvgAndPdf) {
  PlotOptions o;
  o.title = "Mean time per stage";
  o.y_label = "ms per frame";
  BarChart chart({"encoder", "proposed"}, true, o);
  chart.AddSeries({"detect", {1.0, 2.0}});
  chart.AddSeries({"stereo", {3.0, 1.0}});
  const std::string png = chart.Encode(PlotFormat::kPng);
  const std::string svg = chart.Encode(PlotFormat::kSvg);
  const std::string pdf = chart.Encode(PlotFormat::kPdf);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.compare(0, 8, "\x89PNG\r\n\x1a\n"), 0);
  const std::vector<uint8_t> bytes(png.begin(), png.end());
  const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_COLOR);
  ASSERT_FALSE(decoded.empty());
  EXPECT_EQ(cv::norm(decoded, chart.Render(), cv::NORM_INF), 0.0);  // Render() is that PNG
  // SVG and PDF at kPointsPerPixel points per pixel, text as real glyphs.
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("width=\"480pt\" height=\"300pt\""), std::string::npos) << svg.substr(0, 300);
  EXPECT_NE(svg.find("glyph"), std::string::npos);  // fonts, not strokes
  EXPECT_EQ(pdf.compare(0, 5, "%PDF-"), 0);
  EXPECT_NE(pdf.find("/MediaBox [ 0 0 480 300 ]"), std::string::npos);
  EXPECT_NE(pdf.find("/FontFile"), std::string::npos);  // an embedded font
  EXPECT_EQ(ParsePlotFormat("pdf"), PlotFormat::kPdf);
  EXPECT_STREQ(PlotFormatExtension(PlotFormat::kSvg), "svg");
  try {
    ParsePlotFormat("jpeg");
    ADD_FAILURE() << "jpeg accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("expected png, svg or pdf"), std::string::npos);
  }
}

// evo's trajectory coloured by the error: the low-error start is dark (viridis 0), the high-error
// end yellow (viridis 1), and the colour bar stands outside the data.
TEST(CairoPlot, SeriesColouredByValueWithAColourBar) {
  PlotOptions o;
  o.colorbar_label = "error [m]";
  o.equal_axes = true;
  LinePlot plot(o);
  // Error growing from 0 to 1 over 10 m; each step is drawn in the colour of its mean value.
  LineSeries s{"est", {}, {}};
  for (int i = 0; i <= 10; ++i) {
    s.x.push_back(i);
    s.y.push_back(0);
    s.values.push_back(i / 10.0);
  }
  s.thickness_px = 5;
  plot.AddSeries(s);
  const PlotFrame f = plot.Layout();
  ASSERT_GT(f.colorbar.area(), 0);
  EXPECT_FALSE(Overlaps(f.colorbar, f.area));
  EXPECT_FALSE(Overlaps(f.colorbar, f.legend));
  const cv::Mat img = plot.Render();
  const auto around = [&](double x) {
    const cv::Point2d p = f.ToPixel(x, 0);
    return cv::Rect(int(p.x) - 2, int(p.y) - 2, 5, 5);
  };
  EXPECT_GT(CountColor(img, around(0.5), Viridis(0.05), 12), 0);
  EXPECT_GT(CountColor(img, around(9.5), Viridis(0.95), 12), 0);
  EXPECT_EQ(CountColor(img, around(9.6), Viridis(0.0), 25), 0);
  // The bar runs from viridis 1 at the top to 0 at the bottom.
  const cv::Rect& b = f.colorbar;
  EXPECT_GT(CountColor(img, cv::Rect(b.x + 2, b.y + 2, b.width - 4, 4), Viridis(1.0), 15), 0);
  EXPECT_GT(CountColor(img, cv::Rect(b.x + 2, b.br().y - 6, b.width - 4, 4), Viridis(0.0), 15), 0);
  EXPECT_THROW(plot.AddSeries({"bad", {0, 1}, {0, 1}, {-1, -1, -1}, 2, false, false, {1.0}}),
               Error);
}

TEST(CairoPlot, BoxStatisticsAndOutliers) {
  const BoxStats s = ComputeBoxStats({4, 1, 3, 2, 100, NAN});
  EXPECT_EQ(s.count, 5u);
  EXPECT_DOUBLE_EQ(s.q1, 2.0);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.q3, 4.0);
  EXPECT_DOUBLE_EQ(s.whisker_lo, 1.0);
  EXPECT_DOUBLE_EQ(s.whisker_hi, 4.0);  // 100 is beyond q3 + 1.5 IQR = 7: an outlier
  EXPECT_EQ(ComputeBoxStats({}).count, 0u);
  // The box is drawn in its colour between the quartiles.
  BoxPlot box;
  const cv::Scalar green(40, 160, 40);
  box.AddGroup({"v", {1, 2, 3, 4, 5}, green});
  const PlotFrame f = box.Layout();
  const cv::Mat img = box.Render();
  const cv::Point2d mid = f.ToPixel(0.3, 3.0);
  const cv::Point2d median = f.ToPixel(0.5, 3.0);
  EXPECT_GT(CountColor(img, cv::Rect(int(median.x) - 20, int(median.y) - 1, 40, 3), green, 15), 20);
  EXPECT_EQ(CountColor(img, cv::Rect(int(mid.x), int(f.ToPixel(0, 4.6).y), 3, 3), green, 15), 0);
}

TEST(ResultsCsv, UnitsAndQuoting) {
  EXPECT_EQ(MetricUnit("ate.translation_m.rmse"), "m");
  EXPECT_EQ(MetricUnit("ate.rotation_deg.max"), "deg");
  EXPECT_EQ(MetricUnit("rpe.translation_m.count"), "count");
  EXPECT_EQ(MetricUnit("kitti.t_err_percent"), "%");
  EXPECT_EQ(MetricUnit("kitti.r_err_deg_per_100m"), "deg/100m");
  EXPECT_EQ(MetricUnit("kitti.path_length_m"), "m");
  EXPECT_EQ(MetricUnit("paper_axis.x.rmse_mm"), "mm");
  EXPECT_EQ(MetricUnit("counts.matched.mean"), "count/frame");
  EXPECT_EQ(MetricUnit("counts.matched.total"), "count");
  EXPECT_EQ(MetricUnit("timings_ms.detect.p90"), "ms");
  EXPECT_EQ(MetricUnit("run.wall_s"), "s");
  EXPECT_EQ(MetricUnit("ate.scale"), "1");
  const std::string csv =
      FormatResultsCsv({{"enc, v2", "s1", 2, "ate.translation_m.rmse", 0.0123456789012, "m"},
                        {"x", "s\"1", 1, "kitti.t_err_percent", NAN, "%"}});
  EXPECT_EQ(csv,
            "variant,sequence,repeat,metric,value,unit\n"
            "\"enc, v2\",s1,2,ate.translation_m.rmse,0.0123456789,m\n"
            "x,\"s\"\"1\",1,kitti.t_err_percent,,%\n");
}

std::vector<uint8_t> Base64Decode(const std::string& in) {
  std::vector<uint8_t> out;
  static const char* const kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  // Unsigned and masked to the bits still to be emitted: no shift overflows (UBSan).
  uint32_t val = 0;
  int bits = -8;
  for (char c : in) {
    const char* p = std::strchr(kAlphabet, c);
    if (c == '=' || p == nullptr || c == '\0') break;
    val = ((val << 6) | static_cast<uint32_t>(p - kAlphabet)) & 0xFFFFFFu;
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<uint8_t>((val >> bits) & 0xFF));
      bits -= 8;
    }
  }
  return out;
}

TEST(WebGlViewer, EmbedsThePointsAndTheLibraryOnce) {
  ViewerLayer layer;
  layer.name = "first</script>slice";
  layer.xyz = {1.5f, -2.0f, 0.25f, 3.0f, 4.0f, 5.0f};
  layer.src = {0, 1};
  layer.trajectory = {0, 0, 0, 1, 0, 0};
  const std::string first = PointCloudViewerHtml("v0", "map", {layer}, {}, true);
  const std::string second = PointCloudViewerHtml("v1", "map", {layer}, {}, false);
  EXPECT_NE(first.find("window.sbViewer"), std::string::npos);
  EXPECT_EQ(second.find("window.sbViewer"), std::string::npos);
  EXPECT_NE(second.find("<canvas id=\"v1\""), std::string::npos);
  // A name cannot end the script early.
  EXPECT_EQ(second.find("first</script>"), std::string::npos);
  // The points decode to the floats given, in order.
  const size_t at = second.find("xyz: \"") + 6;
  const std::string b64 = second.substr(at, second.find('"', at) - at);
  const std::vector<uint8_t> bytes = Base64Decode(b64);
  ASSERT_EQ(bytes.size(), 6 * sizeof(float));
  float xyz[6];
  std::memcpy(xyz, bytes.data(), bytes.size());
  EXPECT_EQ(xyz[0], 1.5f);
  EXPECT_EQ(xyz[1], -2.0f);
  EXPECT_EQ(xyz[5], 5.0f);
  EXPECT_NE(ReportStatusHtml().find("id=\"sb-status\""), std::string::npos);
}

}  // namespace
}  // namespace stereobench
