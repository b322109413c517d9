// PNG plots: requested size, series pixels where the series passes, background elsewhere.
#include "stereobench/reports/plot.h"

#include "stereobench/error.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <string>
#include <unistd.h>

namespace stereobench {
namespace {

// Whether any pixel within `radius` of `p` has colour `c` (within `tol` per channel).
bool HasColorNear(const cv::Mat& img, cv::Point2d p, const cv::Scalar& c, int radius = 1,
                  int tol = 10) {
  const int cx = static_cast<int>(std::lround(p.x)), cy = static_cast<int>(std::lround(p.y));
  for (int y = cy - radius; y <= cy + radius; ++y) {
    for (int x = cx - radius; x <= cx + radius; ++x) {
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      const cv::Vec3b v = img.at<cv::Vec3b>(y, x);
      if (std::abs(v[0] - c[0]) <= tol && std::abs(v[1] - c[1]) <= tol &&
          std::abs(v[2] - c[2]) <= tol) {
        return true;
      }
    }
  }
  return false;
}

TEST(LinePlot, SizeAndSeriesPixels) {
  PlotOptions o;
  o.width_px = 640;
  o.height_px = 400;
  o.title = "ATE over time";
  o.x_label = "t [s]";
  o.y_label = "error [m]";
  LinePlot plot(o);
  const cv::Scalar red(0, 0, 220), blue(200, 60, 0);
  // A horizontal line at y = 0.5 for x in [0, 10] and a rising line from (0, 0) to (10, 1).
  plot.AddSeries({"flat", {0, 5, 10}, {0.5, 0.5, 0.5}, red, 3});
  plot.AddSeries({"rising", {0, 10}, {0, 1}, blue, 3});
  const cv::Mat img = plot.Render();
  ASSERT_EQ(img.cols, 640);
  ASSERT_EQ(img.rows, 400);
  ASSERT_EQ(img.type(), CV_8UC3);
  const PlotFrame f = plot.Layout();
  EXPECT_LE(f.x_min, 0.0);
  EXPECT_GE(f.x_max, 10.0);
  EXPECT_TRUE(HasColorNear(img, f.ToPixel(2.0, 0.5), red));
  EXPECT_TRUE(HasColorNear(img, f.ToPixel(7.5, 0.5), red));
  EXPECT_TRUE(HasColorNear(img, f.ToPixel(2.0, 0.2), blue));
  EXPECT_TRUE(HasColorNear(img, f.ToPixel(8.0, 0.8), blue));
  // Away from both lines there is neither colour.
  EXPECT_FALSE(HasColorNear(img, f.ToPixel(2.0, 0.9), red, 3));
  EXPECT_FALSE(HasColorNear(img, f.ToPixel(8.0, 0.1), blue, 3));
  // Title and labels put dark ink outside the plot area.
  const cv::Mat above = img(cv::Rect(0, 0, img.cols, f.area.y));
  EXPECT_LT(cv::mean(above)[0], 254.0);
}

TEST(LinePlot, EqualAxesKeepMetresPerPixel) {
  PlotOptions o;
  o.equal_axes = true;
  LinePlot plot(o);
  plot.AddSeries({"trajectory", {0, 10, 10}, {0, 0, 1}});
  const PlotFrame f = plot.Layout();
  const double px_per_m_x = (f.area.width - 1) / (f.x_max - f.x_min);
  const double px_per_m_y = (f.area.height - 1) / (f.y_max - f.y_min);
  EXPECT_NEAR(px_per_m_x, px_per_m_y, 1e-9);
  // A 1 m step is as long on screen in x as in y.
  const cv::Point2d a = f.ToPixel(0, 0), bx = f.ToPixel(1, 0), by = f.ToPixel(0, 1);
  EXPECT_NEAR(bx.x - a.x, a.y - by.y, 1e-9);
}

TEST(LinePlot, RejectsMismatchedSeriesAndBadSize) {
  LinePlot plot;
  EXPECT_THROW(plot.AddSeries({"bad", {0, 1}, {0}}), Error);
  PlotOptions tiny;
  tiny.width_px = 10;
  EXPECT_THROW(LinePlot(tiny).Render(), Error);
}

TEST(BarChart, StackedBarsStackInOrder) {
  PlotOptions o;
  o.width_px = 500;
  o.height_px = 350;
  o.y_label = "time per frame [ms]";
  BarChart chart({"encoder", "proposed"}, /*stacked=*/true, o);
  const cv::Scalar green(40, 160, 40), orange(20, 120, 250);
  chart.AddSeries({"detect", {1.0, 2.0}, green});
  chart.AddSeries({"match", {3.0, 1.0}, orange});
  const cv::Mat img = chart.Render();
  ASSERT_EQ(img.size(), cv::Size(500, 350));
  const PlotFrame f = chart.Layout();
  EXPECT_GE(f.y_max, 4.0);
  EXPECT_DOUBLE_EQ(f.y_min, 0.0);
  // Category 0 ("encoder", centred at x = 0.5): detect 0..1, match 1..4.
  EXPECT_TRUE(HasColorNear(img, f.ToPixel(0.5, 0.5), green, 0));
  EXPECT_TRUE(HasColorNear(img, f.ToPixel(0.5, 2.5), orange, 0));
  // Category 1: detect 0..2, match 2..3, nothing above 3.
  EXPECT_TRUE(HasColorNear(img, f.ToPixel(1.5, 1.5), green, 0));
  EXPECT_TRUE(HasColorNear(img, f.ToPixel(1.5, 2.5), orange, 0));
  EXPECT_FALSE(HasColorNear(img, f.ToPixel(1.5, 3.6), orange, 2));
  EXPECT_FALSE(HasColorNear(img, f.ToPixel(1.5, 3.6), green, 2));
  EXPECT_THROW(chart.AddSeries({"short", {1.0}}), Error);
}

TEST(BarChart, GroupedBarsSideBySide) {
  BarChart chart({"a"}, /*stacked=*/false);
  const cv::Scalar c0 = PlotColor(0), c1 = PlotColor(1);
  chart.AddSeries({"s0", {2.0}});
  chart.AddSeries({"s1", {1.0}});
  const cv::Mat img = chart.Render();
  const PlotFrame f = chart.Layout();
  // Bars span x 0.1..0.5 (s0) and 0.5..0.9 (s1).
  EXPECT_TRUE(HasColorNear(img, f.ToPixel(0.3, 1.5), c0, 0));
  EXPECT_TRUE(HasColorNear(img, f.ToPixel(0.7, 0.5), c1, 0));
  EXPECT_FALSE(HasColorNear(img, f.ToPixel(0.7, 1.5), c1, 2));
}

TEST(Png, WriteAndReadBack) {
  LinePlot plot;
  plot.AddSeries({"s", {0, 1}, {0, 1}});
  const cv::Mat img = plot.Render();
  const std::string path = ::testing::TempDir() + "/sb_plot_" + std::to_string(getpid()) + ".png";
  WritePng(path, img);
  const cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.size(), cv::Size(800, 500));
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);  // PNG is lossless
  std::remove(path.c_str());
  EXPECT_THROW(EncodePng(cv::Mat()), Error);
}

}  // namespace
}  // namespace stereobench
