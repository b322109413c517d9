// A minimal detector for loader tests. Compile definitions select its name and behaviour:
//   SB_TEST_NAME       plugin name (string literal)
//   SB_TEST_THROWS     the constructor throws
//   SB_TEST_UNRESOLVED calls a function no library defines (linked without --no-undefined)
//   SB_TEST_VALIDATE   a static Validate refuses max_features 13 and mode slow with more than 50
#include "stereobench/plugin.h"

#include <stdexcept>

#ifdef SB_TEST_UNRESOLVED
extern "C" int sb_test_symbol_nobody_defines(int);
#endif

namespace {

class TestDetector : public stereobench::Detector {
 public:
#ifdef SB_TEST_VALIDATE
  static std::vector<stereobench::ParamProblem> Validate(const stereobench::ParamValues& p) {
    std::vector<stereobench::ParamProblem> problems;
    if (p.GetInt("max_features") == 13) problems.push_back({"max_features", "unlucky, got 13"});
    if (p.GetString("mode") == "slow" && p.GetInt("max_features") > 50) {
      problems.push_back({"", "mode slow takes at most 50 features"});
    }
    return problems;
  }
#endif
  TestDetector(const stereobench::ParamValues& params, const stereobench::HostServices&)
      : count_(static_cast<int>(params.GetInt("max_features"))) {
#ifdef SB_TEST_VALIDATE
    stereobench::ThrowIfInvalid(SB_TEST_NAME, Validate(params));
#endif
#ifdef SB_TEST_THROWS
    throw std::runtime_error("camera calibration file not found (thrown on purpose)");
#endif
#ifdef SB_TEST_UNRESOLVED
    count_ = sb_test_symbol_nobody_defines(count_);
#endif
  }
  int TargetCount() const override { return count_; }
  void Detect(const cv::Mat&, const cv::Mat&, int max_features,
              stereobench::FeatureSet* out) override {
    for (int i = 0; i < max_features; ++i) {
      stereobench::Feature f;
      f.left = cv::Point2f(static_cast<float>(i), 0.f);
      out->features.push_back(f);
    }
  }

 private:
  int count_;
};

const StereobenchParamSpec kParams[] = {
    stereobench::IntParam("max_features", 7, 1, 100, "", "features per frame"),
    stereobench::EnumParam("mode", "fast", "fast,slow", "a choice"),
};

}  // namespace

STEREOBENCH_REGISTER_PLUGIN(TestDetector, SB_TEST_NAME, "0.0.1", "loader test detector", kParams,
                            SB_FLAG_NONE)
