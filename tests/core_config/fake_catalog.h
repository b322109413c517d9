// A PluginCatalog of static plugin infos, built with the params.h helpers, so that the pipeline
// and dataset-spec parsers can be tested without loading shared libraries.
#ifndef STEREOBENCH_TESTS_CORE_CONFIG_FAKE_CATALOG_H_
#define STEREOBENCH_TESTS_CORE_CONFIG_FAKE_CATALOG_H_

#include "stereobench/host/catalog.h"
#include "stereobench/params.h"
#include "stereobench/plugin_abi.h"

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

namespace stereobench {

namespace fake {

constexpr StereobenchParamSpec kOrb[] = {
    IntParam("n_features", 1500, 1, 100000, "", "features to keep"),
    DoubleParam("scale_factor", 1.2, 1.0, 2.0, "", "pyramid scale"),
    EnumParam("score_type", "harris", "harris,fast", "corner score"),
};
constexpr StereobenchParamSpec kShiTomasi[] = {
    IntParam("max_features", 25, 1, 100000, "", "features to keep"),
    DoubleParam("min_distance_px", 20, 0, 1000, "px", "minimum spacing"),
};
constexpr StereobenchParamSpec kRowDescriptor[] = {
    DoubleParam("max_row_diff_px", 1.0, 0, 10, "px", "epipolar tolerance"),
    DoubleParam("ratio", 0.8, 0, 1, "", "Lowe ratio"),
};
constexpr StereobenchParamSpec kBlockMatching[] = {
    IntParam("window_px", 11, 3, 51, "px", "window side"),
    IntParam("max_disparity_px", 128, 1, 1024, "px", "search range"),
    EnumParam("cost", "sad", "sad,ssd,ncc,census", "matching cost"),
    BoolParam("subpixel", true, "parabola fit"),
};
constexpr StereobenchParamSpec kLkPyramid[] = {
    IntParam("levels", 3, 0, 8, "", "pyramid levels"),
    IntParam("window_px", 21, 3, 101, "px", "window side"),
};
constexpr StereobenchParamSpec kDescriptorTracker[] = {
    IntParam("max_distance", 64, 0, 256, "", "Hamming gate"),
};
constexpr StereobenchParamSpec kMeanShift[] = {
    DoubleParam("bandwidth_m", 0.1, 0, 10, "m", "kernel bandwidth"),
};
constexpr StereobenchParamSpec kRigid[] = {
    IntParam("ransac_iterations", 100, 1, 10000, "", "RANSAC iterations"),
};
constexpr StereobenchParamSpec kEkf[] = {
    DoubleParam("vision_sigma_m", 0.05, 1e-6, 10, "m", "vision noise"),
    StringParam("label", "", "free text"),
    EnumParam("model", "unicycle", "unicycle,ackermann", "motion model"),
};
constexpr StereobenchParamSpec kSynthetic[] = {
    IntParam("seed", 1, 0, 2147483647, "", "random seed"),
    DoubleParam("noise_px", 0.5, 0, 10, "px", "image noise"),
    EnumParam("texture", "checker", "checker,noise,photo", "wall texture"),
};

constexpr StereobenchPluginInfo Info(uint32_t kind, uint32_t flags, const char* name,
                                     const StereobenchParamSpec* params, uint32_t num_params) {
  return {sizeof(StereobenchPluginInfo),
          STEREOBENCH_ABI_VERSION,
          kind,
          1,
          flags,
          name,
          "1.0.0",
          "fake",
          "",
          params,
          num_params,
          nullptr,
          nullptr,
          nullptr};
}

#define SB_FAKE(kind, flags, name, params) \
  Info(kind, flags, name, params, static_cast<uint32_t>(sizeof(params) / sizeof(params[0])))

inline const std::vector<StereobenchPluginInfo>& Infos() {
  static const std::vector<StereobenchPluginInfo> infos = {
      SB_FAKE(SB_KIND_DETECTOR, SB_FLAG_PROVIDES_DESCRIPTORS, "orb", kOrb),
      SB_FAKE(SB_KIND_DETECTOR, SB_FLAG_NONE, "shi_tomasi", kShiTomasi),
      SB_FAKE(SB_KIND_STEREO, SB_FLAG_NEEDS_DESCRIPTORS, "row_descriptor", kRowDescriptor),
      SB_FAKE(SB_KIND_STEREO, SB_FLAG_NONE, "block_matching", kBlockMatching),
      SB_FAKE(SB_KIND_TRACKER, SB_FLAG_NONE, "lk_pyramid", kLkPyramid),
      SB_FAKE(SB_KIND_TRACKER, SB_FLAG_NEEDS_DESCRIPTORS, "descriptor", kDescriptorTracker),
      SB_FAKE(SB_KIND_ESTIMATOR, SB_FLAG_NEEDS_TRACKS, "mean_shift", kMeanShift),
      SB_FAKE(SB_KIND_ESTIMATOR, SB_FLAG_NONE, "rigid_3d3d", kRigid),
      SB_FAKE(SB_KIND_FUSION, SB_FLAG_NEEDS_ODOMETRY, "ekf", kEkf),
      Info(SB_KIND_FUSION, SB_FLAG_NEEDS_ODOMETRY, "dead_reckoning", nullptr, 0),
      SB_FAKE(SB_KIND_SOURCE, SB_FLAG_NONE, "synthetic", kSynthetic),
      Info(SB_KIND_SOURCE, SB_FLAG_NONE, "native", nullptr, 0),
      Info(SB_KIND_SOURCE, SB_FLAG_NONE, "kitti", nullptr, 0),
  };
  return infos;
}

#undef SB_FAKE

}  // namespace fake

class FakeCatalog : public PluginCatalog {
 public:
  static const FakeCatalog& Get() {
    static const FakeCatalog catalog;
    return catalog;
  }

  const StereobenchPluginInfo* Find(uint32_t kind, const std::string& name) const override {
    for (const StereobenchPluginInfo& info : fake::Infos()) {
      if (info.kind == kind && name == info.name) return &info;
    }
    return nullptr;
  }
  std::vector<const StereobenchPluginInfo*> OfKind(uint32_t kind) const override {
    std::vector<const StereobenchPluginInfo*> out;
    for (const StereobenchPluginInfo& info : fake::Infos()) {
      if (info.kind == kind) out.push_back(&info);
    }
    std::sort(out.begin(), out.end(),
              [](const auto* a, const auto* b) { return std::strcmp(a->name, b->name) < 0; });
    return out;
  }
};

}  // namespace stereobench

#endif  // STEREOBENCH_TESTS_CORE_CONFIG_FAKE_CATALOG_H_
