// shi_tomasi: corners of rendered shapes at the right pixels; max_features, min_distance, mask
// and grid bucketing respected.
#include "test_util.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

namespace stereobench {
namespace {

using test::Make;

// A checkerboard of `square_px` squares whose inner corners lie at multiples of square_px
// (between pixels square_px - 1 and square_px, i.e. at square_px - 0.5 in pixel-centre units).
cv::Mat Checkerboard(int width, int height, int square_px, int dark, int bright) {
  cv::Mat img(height, width, CV_8U);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      img.at<uint8_t>(y, x) = ((x / square_px + y / square_px) % 2) ? bright : dark;
    }
  }
  return img;
}

double DistanceToLattice(const cv::Point2f& p, int square_px) {
  const double gx = std::round((p.x + 0.5) / square_px) * square_px - 0.5;
  const double gy = std::round((p.y + 0.5) / square_px) * square_px - 0.5;
  return std::hypot(p.x - gx, p.y - gy);
}

TEST(ShiTomasi, FindsRectangleCorners) {
  cv::Mat img(240, 320, CV_8U, cv::Scalar(30));
  // Filled rectangles spanning [x0, x1] x [y0, y1] inclusive: corners at x0 - 0.5 / x1 + 0.5.
  const std::vector<cv::Rect> rects = {{40, 30, 80, 60}, {180, 40, 100, 50}, {70, 140, 160, 70}};
  std::vector<cv::Point2f> corners;
  for (const cv::Rect& r : rects) {
    cv::rectangle(img, r, cv::Scalar(220), cv::FILLED);
    const float x0 = r.x - 0.5f, x1 = r.x + r.width - 0.5f;
    const float y0 = r.y - 0.5f, y1 = r.y + r.height - 0.5f;
    corners.insert(corners.end(), {{x0, y0}, {x1, y0}, {x0, y1}, {x1, y1}});
  }
  auto det = Make<Detector>("shi_tomasi");
  EXPECT_EQ(det->TargetCount(), 25);
  FeatureSet fs;
  det->Detect(img, cv::Mat(), det->TargetCount(), &fs);
  // Straight edges have a zero minimum eigenvalue: only the 12 corners pass min_eigenvalue.
  ASSERT_EQ(fs.size(), corners.size());
  for (const cv::Point2f& c : corners) {
    double best = 1e9;
    for (const Feature& f : fs.features) best = std::min<double>(best, cv::norm(f.left - c));
    // A minimum-eigenvalue detector peaks up to window_px / 2 inside a 90-degree corner (the
    // window holds more edge there), so integer detections are within 7 / 2 * sqrt(2) + 1 px.
    EXPECT_LT(best, 6.0) << "corner " << c << " not found";
  }
  for (const Feature& f : fs.features) {
    EXPECT_EQ(f.id, -1);
    EXPECT_EQ(f.origin, FeatureOrigin::kDetected);
    EXPECT_GT(f.response, 1.0f);
  }
}

TEST(ShiTomasi, SubpixelRefinementMovesToTheCorner) {
  cv::Mat img(120, 160, CV_8U, cv::Scalar(30));
  cv::rectangle(img, cv::Rect(40, 30, 80, 60), cv::Scalar(220), cv::FILLED);
  ParamValues p;
  p.Set("subpixel", true);
  auto det = Make<Detector>("shi_tomasi", p);
  FeatureSet fs;
  det->Detect(img, cv::Mat(), 25, &fs);
  ASSERT_EQ(fs.size(), 4u);
  const std::vector<cv::Point2f> corners = {
      {39.5f, 29.5f}, {119.5f, 29.5f}, {39.5f, 89.5f}, {119.5f, 89.5f}};
  for (const cv::Point2f& c : corners) {
    double best = 1e9;
    for (const Feature& f : fs.features) best = std::min<double>(best, cv::norm(f.left - c));
    EXPECT_LT(best, 0.5) << "corner " << c;
  }
}

TEST(ShiTomasi, RespectsMaxFeaturesAndOrdersByStrength) {
  const cv::Mat img = Checkerboard(640, 480, 40, 40, 200);
  auto det = Make<Detector>("shi_tomasi");
  FeatureSet fs;
  det->Detect(img, cv::Mat(), 25, &fs);
  ASSERT_EQ(fs.size(), 25u);
  for (size_t i = 1; i < fs.size(); ++i) {
    EXPECT_GE(fs.features[i - 1].response, fs.features[i].response);
  }
  // At an X junction the response is flat while both edges cross the window: within ~2 px.
  for (const Feature& f : fs.features) EXPECT_LT(DistanceToLattice(f.left, 40), 3.0) << f.left;
  // The caller's count wins over max_features (the host asks for the replacements only).
  FeatureSet few;
  det->Detect(img, cv::Mat(), 7, &few);
  EXPECT_EQ(few.size(), 7u);
}

TEST(ShiTomasi, RespectsMinDistance) {
  const cv::Mat img = Checkerboard(640, 480, 20, 40, 200);
  ParamValues p;
  p.Set("min_distance_px", 50.0);
  p.Set("max_features", int64_t{500});
  auto det = Make<Detector>("shi_tomasi", p);
  FeatureSet fs;
  det->Detect(img, cv::Mat(), 500, &fs);
  ASSERT_GT(fs.size(), 30u);
  for (size_t i = 0; i < fs.size(); ++i) {
    for (size_t j = i + 1; j < fs.size(); ++j) {
      EXPECT_GE(cv::norm(fs.features[i].left - fs.features[j].left), 50.0);
    }
  }
  // With the default 20 px the lattice (20 px apart) is taken nearly whole: far more features.
  auto dense = Make<Detector>("shi_tomasi");
  FeatureSet all;
  dense->Detect(img, cv::Mat(), 500, &all);
  EXPECT_GT(all.size(), 2 * fs.size());
}

TEST(ShiTomasi, RespectsMask) {
  const cv::Mat img = Checkerboard(640, 480, 40, 40, 200);
  cv::Mat mask(img.size(), CV_8U, cv::Scalar(0));
  mask(cv::Rect(320, 0, 320, 480)).setTo(255);
  auto det = Make<Detector>("shi_tomasi");
  FeatureSet fs;
  det->Detect(img, mask, 25, &fs);
  ASSERT_EQ(fs.size(), 25u);
  for (const Feature& f : fs.features) EXPECT_GE(f.left.x, 320.0f);
  cv::Mat wrong(10, 10, CV_8U, cv::Scalar(255));
  EXPECT_THROW(det->Detect(img, wrong, 25, &fs), std::exception);
}

TEST(ShiTomasi, GridBucketingSpreadsFeatures) {
  // The top-left quadrant has 4x the contrast, hence 16x the eigenvalue, of the others.
  cv::Mat img = Checkerboard(640, 480, 40, 100, 140);
  Checkerboard(320, 240, 40, 40, 200).copyTo(img(cv::Rect(0, 0, 320, 240)));
  auto quadrant = [](const cv::Point2f& p) { return (p.x >= 320 ? 1 : 0) + (p.y >= 240 ? 2 : 0); };

  auto plain = Make<Detector>("shi_tomasi");
  FeatureSet fs;
  plain->Detect(img, cv::Mat(), 8, &fs);
  ASSERT_EQ(fs.size(), 8u);
  for (const Feature& f : fs.features) EXPECT_EQ(quadrant(f.left), 0) << f.left;

  ParamValues p;
  p.Set("grid_cols", int64_t{2});
  p.Set("grid_rows", int64_t{2});
  auto grid = Make<Detector>("shi_tomasi", p);
  FeatureSet spread;
  grid->Detect(img, cv::Mat(), 8, &spread);
  ASSERT_EQ(spread.size(), 8u);
  int count[4] = {0, 0, 0, 0};
  for (const Feature& f : spread.features) ++count[quadrant(f.left)];
  for (int q = 0; q < 4; ++q) EXPECT_EQ(count[q], 2) << "quadrant " << q;
}

TEST(ShiTomasi, AbsoluteThresholdRejectsFlatAndWeakImages) {
  // A faint checkerboard: contrast 1 grey level gives a KLT min eigenvalue far below 100.
  const cv::Mat faint = Checkerboard(320, 240, 40, 100, 101);
  ParamValues p;
  p.Set("min_eigenvalue", 100.0);
  auto det = Make<Detector>("shi_tomasi", p);
  FeatureSet fs;
  det->Detect(faint, cv::Mat(), 25, &fs);
  EXPECT_EQ(fs.size(), 0u);
  det->Detect(Checkerboard(320, 240, 40, 40, 200), cv::Mat(), 25, &fs);
  EXPECT_GT(fs.size(), 10u);
  FeatureSet flat;
  det->Detect(cv::Mat(240, 320, CV_8U, cv::Scalar(128)), cv::Mat(), 25, &flat);
  EXPECT_EQ(flat.size(), 0u);
}

TEST(ShiTomasi, RejectsEvenWindow) {
  ParamValues p;
  p.Set("window_px", int64_t{8});
  EXPECT_THROW(Make<Detector>("shi_tomasi", p), std::exception);
}

}  // namespace
}  // namespace stereobench
