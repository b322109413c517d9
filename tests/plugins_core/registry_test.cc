// The seven plugins load through the real loader, with complete parameter schemas.
#include "test_util.h"

#include <gtest/gtest.h>

#include <string>

namespace stereobench {
namespace {

TEST(PluginsCore, AllLoadWithDocumentedParameters) {
  const PluginRegistry& reg = test::Registry();
  for (const std::string& refusal : reg.refusals()) ADD_FAILURE() << refusal;
  const std::pair<uint32_t, const char*> expected[] = {
      {SB_KIND_DETECTOR, "shi_tomasi"},  {SB_KIND_STEREO, "block_matching"},
      {SB_KIND_TRACKER, "lk_pyramid"},   {SB_KIND_ESTIMATOR, "rigid_3d3d"},
      {SB_KIND_ESTIMATOR, "mean_shift"}, {SB_KIND_FUSION, "dead_reckoning"},
      {SB_KIND_FUSION, "ekf"},
  };
  for (const auto& [kind, name] : expected) {
    const StereobenchPluginInfo* info = reg.Find(kind, name);
    ASSERT_NE(info, nullptr) << name;
    EXPECT_GT(info->num_params, 0u) << name;
    for (uint32_t i = 0; i < info->num_params; ++i) {
      const StereobenchParamSpec& spec = info->params[i];
      EXPECT_NE(spec.unit, nullptr) << name << "." << spec.name;
      ASSERT_NE(spec.doc, nullptr) << name << "." << spec.name;
      EXPECT_GT(std::string(spec.doc).size(), 10u) << name << "." << spec.name;
    }
  }
  EXPECT_TRUE(reg.Find(SB_KIND_ESTIMATOR, "mean_shift")->flags & SB_FLAG_NEEDS_TRACKS);
  EXPECT_TRUE(reg.Find(SB_KIND_ESTIMATOR, "rigid_3d3d")->flags & SB_FLAG_NEEDS_TRACKS);
}

// The paper defaults are what a pipeline gets when it sets nothing.
TEST(PluginsCore, PaperDefaults) {
  const PluginRegistry& reg = test::Registry();
  const ParamValues st =
      PluginRegistry::WithDefaults(*reg.Find(SB_KIND_DETECTOR, "shi_tomasi"), ParamValues{});
  EXPECT_EQ(st.GetInt("max_features"), 25);
  EXPECT_EQ(st.GetDouble("min_distance_px"), 20);
  EXPECT_EQ(st.GetInt("window_px"), 7);
  EXPECT_EQ(st.GetDouble("min_eigenvalue"), 1);
  EXPECT_TRUE(st.GetBool("smooth_before_selecting"));
  EXPECT_EQ(st.GetDouble("smooth_sigma_fact"), 0.1);
  const ParamValues ms =
      PluginRegistry::WithDefaults(*reg.Find(SB_KIND_ESTIMATOR, "mean_shift"), ParamValues{});
  EXPECT_EQ(ms.GetDouble("outlier_gate_m"), 0.40);
  const ParamValues lk =
      PluginRegistry::WithDefaults(*reg.Find(SB_KIND_TRACKER, "lk_pyramid"), ParamValues{});
  EXPECT_EQ(lk.GetInt("max_iterations"), 10);
  const ParamValues ekf =
      PluginRegistry::WithDefaults(*reg.Find(SB_KIND_FUSION, "ekf"), ParamValues{});
  EXPECT_DOUBLE_EQ(ekf.GetDouble("gate_chi2"), 11.34);
}

}  // namespace
}  // namespace stereobench
