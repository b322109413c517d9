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

// The reference of KLT's trackability the plugin computes in one fused pass: the gradients with
// KLT's kernels (sigma 1, smoothing folded in, as in the plugin's header comment), their products
// box-summed with OpenCV and the minimum eigenvalue in double. Every reported response must be
// the reference's value at that pixel and a 3x3 local maximum of it, and no candidate the
// reference ranks above the weakest reported one may be missing unless a stronger selected
// feature lies within min_distance_px.
cv::Mat ReferenceMinEigen(const cv::Mat& image, int window) {
  auto kernels = [](double sigma, cv::Mat* gauss, cv::Mat* deriv) {
    int hg = 35, hd = 35;
    while (hg > 0 && std::exp(-hg * hg / (2 * sigma * sigma)) < 0.01) --hg;
    while (hd > 1 &&
           hd * std::exp(-hd * hd / (2 * sigma * sigma)) / (sigma * std::exp(-0.5)) < 0.01) {
      --hd;
    }
    *gauss = cv::Mat(2 * hg + 1, 1, CV_64F);
    *deriv = cv::Mat(2 * hd + 1, 1, CV_64F);
    double sum = 0, den = 0;
    for (int i = -hg; i <= hg; ++i) sum += std::exp(-i * i / (2 * sigma * sigma));
    for (int i = -hg; i <= hg; ++i) {
      gauss->at<double>(i + hg) = std::exp(-i * i / (2 * sigma * sigma)) / sum;
    }
    for (int i = -hd; i <= hd; ++i) den += i * i * std::exp(-i * i / (2 * sigma * sigma));
    for (int i = -hd; i <= hd; ++i) {
      deriv->at<double>(i + hd) = i * std::exp(-i * i / (2 * sigma * sigma)) / den;
    }
  };
  cv::Mat g, d, sg, unused;
  kernels(1.0, &g, &d);
  kernels(0.1 * window, &sg, &unused);
  cv::Mat smoothed;
  cv::sepFilter2D(image, smoothed, CV_64F, sg, sg);
  cv::Mat gx, gy;
  cv::sepFilter2D(smoothed, gx, CV_64F, d, g);
  cv::sepFilter2D(smoothed, gy, CV_64F, g, d);
  cv::Mat xx = gx.mul(gx), xy = gx.mul(gy), yy = gy.mul(gy);
  for (cv::Mat* m : {&xx, &xy, &yy}) {
    cv::boxFilter(*m, *m, CV_64F, cv::Size(window, window), cv::Point(-1, -1), false);
  }
  cv::Mat e(image.size(), CV_64F);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const double a = xx.at<double>(y, x), b = xy.at<double>(y, x), c = yy.at<double>(y, x);
      e.at<double>(y, x) = 0.5 * (a + c - std::sqrt((a - c) * (a - c) + 4 * b * b));
    }
  }
  return e;
}

TEST(ShiTomasi, ResponsesMatchAReferenceMinEigenvalue) {
  cv::Mat img(200, 300, CV_8U);
  cv::RNG rng(7);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 2.0);
  ParamValues p;
  p.Set("max_features", int64_t{150});
  p.Set("min_distance_px", 8.0);
  auto det = Make<Detector>("shi_tomasi", p);
  FeatureSet fs;
  det->Detect(img, cv::Mat(), 150, &fs);
  ASSERT_EQ(fs.size(), 150u);
  const cv::Mat ref = ReferenceMinEigen(img, 7);
  const int border = 3 + 5;  // window half + the folded gradient kernel's half
  for (const Feature& f : fs.features) {
    const int x = static_cast<int>(f.left.x), y = static_cast<int>(f.left.y);
    ASSERT_TRUE(x >= border && y >= border && x < img.cols - border && y < img.rows - border);
    const double r = ref.at<double>(y, x);
    EXPECT_NEAR(f.response, r, 1e-3 * r + 1e-3) << "at " << f.left;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        EXPECT_LE(ref.at<double>(y + dy, x + dx), r * (1 + 1e-3)) << "not a maximum at " << f.left;
      }
    }
  }
  // Strongest first, and the selection is greedy: a local maximum of the reference stronger than
  // the weakest selected feature is either selected or within min_distance of a stronger one.
  for (size_t i = 1; i < fs.size(); ++i)
    EXPECT_GE(fs.features[i - 1].response, fs.features[i].response);
  const double weakest = fs.features.back().response;
  int checked = 0;
  for (int y = border; y < img.rows - border; ++y) {
    for (int x = border; x < img.cols - border; ++x) {
      const double v = ref.at<double>(y, x);
      if (v <= weakest * (1 + 1e-3)) continue;
      bool local_max = true;
      for (int dy = -1; dy <= 1 && local_max; ++dy) {
        for (int dx = -1; dx <= 1; ++dx)
          local_max = local_max && ref.at<double>(y + dy, x + dx) <= v;
      }
      if (!local_max) continue;
      bool explained = false;
      for (const Feature& f : fs.features) {
        const double dist = std::hypot(f.left.x - x, f.left.y - y);
        if (dist < 0.5 || (dist < 8.0 && f.response >= v * (1 - 1e-3))) explained = true;
      }
      EXPECT_TRUE(explained) << "strong maximum at (" << x << ", " << y << ") left out";
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(ShiTomasi, RejectsEvenWindow) {
  ParamValues p;
  p.Set("window_px", int64_t{8});
  EXPECT_THROW(Make<Detector>("shi_tomasi", p), std::exception);
}

}  // namespace
}  // namespace stereobench

namespace stereobench {
namespace {

using test::Make;

// The host spaces replacement detections by Detector::MinDistancePx (interfaces.h): a detector
// that spaces its own detections gives its spacing, the others the host's 8 px.
TEST(Detector, MinDistancePxIsTheDetectorsOwnSpacing) {
  ParamValues p;
  p.Set("min_distance_px", 13.5);
  EXPECT_EQ(Make<Detector>("shi_tomasi", p)->MinDistancePx(), 13.5);
  EXPECT_EQ(Make<Detector>("shi_tomasi")->MinDistancePx(), 20.0);  // its default
  EXPECT_EQ(Make<Detector>("orb")->MinDistancePx(), 8.0);
}

}  // namespace
}  // namespace stereobench
