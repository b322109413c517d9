// The OpenCV detector plugins, loaded through the real loader, on synthetic textured images.
#include "methods_test_util.h"

#include <gtest/gtest.h>

#include <string>

namespace stereobench {
namespace {

using methods_test::Create;
using methods_test::Registry;
using methods_test::TexturedImage;

struct DetectorCase {
  const char* name;
  bool descriptors;
  int descriptor_type;  // expected cv::Mat type of the descriptor rows
};

class DetectorTest : public ::testing::TestWithParam<DetectorCase> {
 protected:
  PluginInstance<Detector> Make(int n_features, int grid = 1) {
    ParamValues p;
    p.Set("n_features", int64_t{n_features});
    p.Set("grid_cols", int64_t{grid});
    p.Set("grid_rows", int64_t{grid});
    return Create<Detector>(GetParam().name, p);
  }
};

TEST_P(DetectorTest, FlagsMatchDescriptorOutput) {
  const StereobenchPluginInfo* info = Registry().Find(SB_KIND_DETECTOR, GetParam().name);
  ASSERT_NE(info, nullptr) << GetParam().name << " not installed";
  EXPECT_EQ((info->flags & SB_FLAG_PROVIDES_DESCRIPTORS) != 0, GetParam().descriptors);
}

TEST_P(DetectorTest, FindsStrongestFeaturesWithDescriptors) {
  const cv::Mat image = TexturedImage(640, 480, 1);
  auto det = Make(300);
  EXPECT_EQ(det->TargetCount(), 300);
  FeatureSet out;
  det->Detect(image, cv::Mat(), det->TargetCount(), &out);
  ASSERT_GE(out.size(), 200u) << "too few features on a textured image";
  ASSERT_LE(out.size(), 300u);
  for (size_t i = 0; i < out.size(); ++i) {
    const Feature& f = out.features[i];
    EXPECT_EQ(f.id, -1);
    EXPECT_EQ(f.origin, FeatureOrigin::kDetected);
    EXPECT_TRUE(f.left.x >= 0 && f.left.y >= 0 && f.left.x < 640 && f.left.y < 480);
    if (i > 0) {
      EXPECT_GE(out.features[i - 1].response, f.response) << "not strongest first";
    }
    if (GetParam().descriptors) {
      EXPECT_EQ(f.descriptor_row, static_cast<int>(i));
    } else {
      EXPECT_EQ(f.descriptor_row, -1);
    }
  }
  if (GetParam().descriptors) {
    EXPECT_EQ(out.descriptors.rows, static_cast<int>(out.size()));
    EXPECT_EQ(out.descriptors.type(), GetParam().descriptor_type);
  } else {
    EXPECT_TRUE(out.descriptors.empty());
  }
}

TEST_P(DetectorTest, HonoursMaxFeaturesAndAppends) {
  const cv::Mat image = TexturedImage(640, 480, 2);
  auto det = Make(300);
  FeatureSet out;
  det->Detect(image, cv::Mat(), 40, &out);
  ASSERT_GT(out.size(), 0u);
  EXPECT_LE(out.size(), 40u);
  const size_t first = out.size();
  det->Detect(image, cv::Mat(), 25, &out);
  EXPECT_GT(out.size(), first);
  EXPECT_LE(out.size(), first + 25);
  if (GetParam().descriptors) {
    EXPECT_EQ(out.descriptors.rows, static_cast<int>(out.size()));
    EXPECT_EQ(out.features.back().descriptor_row, static_cast<int>(out.size()) - 1);
  }
  FeatureSet none;
  det->Detect(image, cv::Mat(), 0, &none);
  EXPECT_EQ(none.size(), 0u);
}

TEST_P(DetectorTest, HonoursMask) {
  const cv::Mat image = TexturedImage(640, 480, 3);
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
  mask(cv::Rect(320, 0, 320, 240)).setTo(255);  // top-right quadrant only
  auto det = Make(300);
  FeatureSet out;
  det->Detect(image, mask, 300, &out);
  ASSERT_GT(out.size(), 30u);
  for (const Feature& f : out.features) {
    EXPECT_GE(f.left.x, 319.5f);
    EXPECT_LT(f.left.y, 240.5f);
  }
}

TEST_P(DetectorTest, GridBucketingSpreadsFeatures) {
  // Full contrast on the left half, 65 % on the right: the globally strongest features crowd
  // into the left half, a 2x2 grid gives each half its share.
  cv::Mat image = TexturedImage(640, 480, 4);
  cv::Mat right_half = image(cv::Rect(320, 0, 320, 480));
  right_half.convertTo(right_half, CV_8U, 0.65, 128 * 0.35);
  auto right_fraction = [&](int grid) {
    auto det = Make(200, grid);
    FeatureSet out;
    det->Detect(image, cv::Mat(), 200, &out);
    int right = 0;
    for (const Feature& f : out.features) right += f.left.x >= 320;
    return out.size() ? static_cast<double>(right) / out.size() : 0.0;
  };
  const double plain = right_fraction(1);
  const double bucketed = right_fraction(2);
  EXPECT_LT(plain, 0.3) << "test image does not favour the left half";
  EXPECT_GE(bucketed, 0.45);
}

TEST_P(DetectorTest, RejectsWrongImageType) {
  auto det = Make(100);
  FeatureSet out;
  EXPECT_THROW(det->Detect(cv::Mat(10, 10, CV_8UC3), cv::Mat(), 10, &out), Error);
}

INSTANTIATE_TEST_SUITE_P(Plugins, DetectorTest,
                         ::testing::Values(DetectorCase{"orb", true, CV_8UC1},
                                           DetectorCase{"fast", false, 0},
                                           DetectorCase{"akaze", true, CV_8UC1},
                                           DetectorCase{"sift", true, CV_32FC1},
                                           DetectorCase{"brisk", true, CV_8UC1}),
                         [](const ::testing::TestParamInfo<DetectorCase>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace stereobench
