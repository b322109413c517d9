// lk_pyramid: a known translation of a textured image is tracked; features leaving the image are
// dropped; the odometry prior brings a motion too large for the pyramid within reach.
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

namespace stereobench {
namespace {

using test::Make;

FeatureSet Grid(int x0, int x1, int y0, int y1, int step) {
  FeatureSet fs;
  int64_t id = 100;
  for (int y = y0; y <= y1; y += step) {
    for (int x = x0; x <= x1; x += step) {
      Feature f;
      f.id = id++;
      f.left = cv::Point2f(x, y);
      f.track_length = 3;
      f.has_right = true;  // must be cleared on the tracked copy
      fs.features.push_back(f);
    }
  }
  return fs;
}

TEST(LkPyramid, TracksKnownTranslation) {
  const cv::Mat prev = test::MultiScaleTexture(320, 240, 3, 2.0);
  const double dx = 3.5, dy = -2.25;
  const cv::Mat cur = test::Shifted(prev, dx, dy);
  FeatureSet before = Grid(40, 280, 40, 200, 20);
  auto lk = Make<Tracker>("lk_pyramid");
  TrackInput in;
  in.prev_image = &prev;
  in.image = &cur;
  in.prev = &before;
  FeatureSet after;
  lk->Track(in, &after);
  ASSERT_GE(after.size(), before.size() * 95 / 100);
  for (const Feature& f : after.features) {
    const Feature* orig = nullptr;
    for (const Feature& b : before.features) {
      if (b.id == f.id) orig = &b;
    }
    ASSERT_NE(orig, nullptr);
    EXPECT_NEAR(f.left.x, orig->left.x + dx, 0.1);
    EXPECT_NEAR(f.left.y, orig->left.y + dy, 0.1);
    EXPECT_TRUE(f.tracked);
    EXPECT_EQ(f.track_length, 4);
    EXPECT_EQ(f.origin, FeatureOrigin::kTracked);
    EXPECT_FALSE(f.has_right);
  }
}

TEST(LkPyramid, DropsFeaturesLeavingTheImage) {
  // Two crops of one wider texture: the scene moves 25 px to the right, so features within
  // 25 px of the right edge leave the image (no artificial border enters the current image).
  const cv::Mat wide = test::MultiScaleTexture(345, 240, 4, 2.0);
  const cv::Mat prev = wide(cv::Rect(25, 0, 320, 240)).clone();
  const cv::Mat cur = wide(cv::Rect(0, 0, 320, 240)).clone();
  FeatureSet before = Grid(40, 310, 40, 200, 10);
  auto lk = Make<Tracker>("lk_pyramid");
  TrackInput in;
  in.prev_image = &prev;
  in.image = &cur;
  in.prev = &before;
  FeatureSet after;
  lk->Track(in, &after);
  int kept_inside = 0;
  for (const Feature& b : before.features) {
    const Feature* f = nullptr;
    for (const Feature& a : after.features) {
      if (a.id == b.id) f = &a;
    }
    if (b.left.x + 25 > 319) {
      EXPECT_EQ(f, nullptr) << "feature at " << b.left << " should have left the image";
    } else if (b.left.x + 25 < 300 && f != nullptr) {
      ++kept_inside;
      EXPECT_NEAR(f->left.x, b.left.x + 25, 0.1);
    }
  }
  EXPECT_GT(kept_inside, 380);  // of 408 features that stay well inside
}

TEST(LkPyramid, OdometryPriorPredictsLargeMotion) {
  // 60 px of flow with one pyramid level and a 15 px window is out of LK's reach; the prior
  // (camera moving 0.6 m left at 3 m depth, fx = 300) predicts it.
  const cv::Mat prev = test::MultiScaleTexture(400, 240, 5, 2.0);
  const double flow = 60;
  const cv::Mat cur = test::Shifted(prev, flow, 0);
  StereoCalibration calib;
  calib.rectified = {300, 300, 200, 120, 0.1, 400, 240};
  const double z = 3.0;
  FeatureSet before = Grid(30, 300, 30, 210, 15);
  for (Feature& f : before.features) {
    f.cam_point = Eigen::Vector3d((f.left.x - 200) * z / 300, (f.left.y - 120) * z / 300, z);
    f.has_point = true;
  }
  Eigen::Isometry3d cam_prev_from_cam_cur = Eigen::Isometry3d::Identity();
  cam_prev_from_cam_cur.translation() = Eigen::Vector3d(-flow * z / 300, 0, 0);

  auto count_correct = [&](bool use_prior) {
    ParamValues p;
    p.Set("use_prior", use_prior);
    p.Set("max_level", int64_t{1});
    p.Set("window_px", int64_t{15});
    auto lk = Make<Tracker>("lk_pyramid", p);
    TrackInput in;
    in.prev_image = &prev;
    in.image = &cur;
    in.prev = &before;
    in.calibration = &calib;
    in.cam_prev_from_cam_cur_prior = cam_prev_from_cam_cur;
    FeatureSet after;
    lk->Track(in, &after);
    int correct = 0;
    for (const Feature& a : after.features) {
      const Feature& b = before.features[a.id - 100];
      if (std::hypot(a.left.x - b.left.x - flow, a.left.y - b.left.y) < 0.1) ++correct;
    }
    return correct;
  };
  const int with_prior = count_correct(true);
  const int without_prior = count_correct(false);
  EXPECT_GE(with_prior, static_cast<int>(0.9 * before.size()));
  EXPECT_LT(without_prior, static_cast<int>(0.3 * before.size()));
}

// retry_below_fraction: a start 40 px off (no prior here; in a run, a turn the constant-velocity
// prior did not foresee) is out of reach of one level and an 11 px window, so most features are
// lost; the retry with 3 more levels finds them at the true flow, and with the retry off nothing
// changes.
TEST(LkPyramid, RetryWithMoreLevelsWhenMostTracksAreLost) {
  const cv::Mat prev = test::MultiScaleTexture(400, 240, 6, 2.0);
  const double flow = 40;
  const cv::Mat cur = test::Shifted(prev, flow, 0);
  FeatureSet before = Grid(30, 320, 30, 210, 15);
  auto count = [&](double retry_below_fraction, int* correct) {
    ParamValues p;
    p.Set("max_level", int64_t{1});
    p.Set("window_px", int64_t{11});
    p.Set("retry_below_fraction", retry_below_fraction);
    p.Set("retry_extra_levels", int64_t{3});
    auto lk = Make<Tracker>("lk_pyramid", p);
    TrackInput in;
    in.prev_image = &prev;
    in.image = &cur;
    in.prev = &before;
    FeatureSet after;
    lk->Track(in, &after);
    *correct = 0;
    for (const Feature& a : after.features) {
      const Feature& b = before.features[a.id - 100];
      if (std::hypot(a.left.x - b.left.x - flow, a.left.y - b.left.y) < 0.1) ++*correct;
    }
    return static_cast<int>(after.size());
  };
  int correct_off = 0, correct_on = 0;
  const int kept_off = count(0.0, &correct_off);
  const int kept_on = count(0.3, &correct_on);
  EXPECT_LT(kept_off, static_cast<int>(0.3 * before.size()));
  EXPECT_GE(correct_on, static_cast<int>(0.9 * before.size()));
  EXPECT_GE(kept_on, correct_on);
  EXPECT_LE(kept_on - correct_on, static_cast<int>(0.02 * before.size()));
}

// The thesis's KLT parameters. max_residue: a window whose final residue (mean absolute
// difference per pixel) exceeds it is lost. The same 3 px shift tracks with a residue near 0;
// with Gaussian noise of sigma 40 gray levels on the current image every residue is about 30, so
// max_residue 10 loses them all, while without the check (0, the default) they are kept.
TEST(LkPyramid, MaxResidueDropsWindowsThatDoNotMatch) {
  const cv::Mat prev = test::MultiScaleTexture(320, 240, 6, 2.0);
  const cv::Mat cur = test::Shifted(prev, 3.0, 0.0);
  cv::Mat noise(cur.size(), CV_16S);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 0, 40);
  cv::Mat noisy16, noisy;
  cur.convertTo(noisy16, CV_16S);
  noisy16 += noise;
  noisy16.convertTo(noisy, CV_8U);
  FeatureSet before = Grid(40, 280, 40, 200, 20);
  const auto tracked = [&](const cv::Mat& image, double max_residue) {
    ParamValues p;
    p.Set("window_px", int64_t{7});
    p.Set("max_residue", max_residue);
    p.Set("fb_max_px", 0.0);
    auto lk = Make<Tracker>("lk_pyramid", p);
    TrackInput in;
    in.prev_image = &prev;
    in.image = &image;
    in.prev = &before;
    FeatureSet after;
    lk->Track(in, &after);
    return static_cast<int>(after.size());
  };
  const int n = static_cast<int>(before.size());
  EXPECT_GE(tracked(cur, 10.0), n * 9 / 10);
  EXPECT_EQ(tracked(noisy, 10.0), 0);
  EXPECT_GE(tracked(noisy, 0.0), n * 9 / 10);
}

// search_range_px sets the pyramid as KLT's KLTChangeTCPyramid does, replacing max_level: with
// the thesis's window 7 a range of 15 px gives two levels 4x apart (OpenCV max_level 2), 3 px
// (below the half window) one level (max_level 0), 40 px three levels 8x apart (max_level 6).
// The tracked positions are exactly those of that max_level, and the 15 px pyramid reaches a
// 10 px motion that one level does not.
TEST(LkPyramid, SearchRangeSetsThePyramidAsKltDoes) {
  const cv::Mat prev = test::MultiScaleTexture(320, 240, 7, 2.0);
  const double flow = 10.0;
  const cv::Mat cur = test::Shifted(prev, flow, 0.0);
  FeatureSet before = Grid(40, 260, 40, 200, 20);
  const auto track = [&](double search_range_px, int64_t max_level) {
    ParamValues p;
    p.Set("window_px", int64_t{7});
    p.Set("search_range_px", search_range_px);
    p.Set("max_level", max_level);
    p.Set("fb_max_px", 0.0);
    p.Set("epsilon_px", 0.1);
    auto lk = Make<Tracker>("lk_pyramid", p);
    TrackInput in;
    in.prev_image = &prev;
    in.image = &cur;
    in.prev = &before;
    FeatureSet after;
    lk->Track(in, &after);
    std::vector<std::pair<int64_t, cv::Point2f>> out;
    for (const Feature& a : after.features) out.emplace_back(a.id, a.left);
    return out;
  };
  const auto correct = [&](const std::vector<std::pair<int64_t, cv::Point2f>>& tracked) {
    int ok = 0;
    for (const auto& [id, p] : tracked) {
      const Feature& b = before.features[id - 100];
      if (std::hypot(p.x - b.left.x - flow, p.y - b.left.y) < 0.3) ++ok;
    }
    return ok;
  };
  const auto range15 = track(15.0, 5), range3 = track(3.0, 5), range40 = track(40.0, 0);
  EXPECT_EQ(range15, track(0.0, 2));
  EXPECT_EQ(range3, track(0.0, 0));
  EXPECT_EQ(range40, track(0.0, 6));
  EXPECT_NE(range15, track(0.0, 5));
  const int n = static_cast<int>(before.size());
  EXPECT_GE(correct(range15), n * 8 / 10);
  EXPECT_LT(correct(range3), correct(range15) / 2);
}

}  // namespace
}  // namespace stereobench
