// The `synthetic` source plugin: location = scenario name, optionally with a query of generator
// options ("straight?seed=2&frames=50"). The sequence is generated on first use into the cache
// (see EnsureSyntheticSequence) and then replayed like a native one.
#include "stereobench/datasets/native_format.h"
#include "stereobench/datasets/synthetic.h"
#include "stereobench/plugin.h"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace {

using stereobench::Error;
using stereobench::ErrorCode;
namespace ds = stereobench::datasets;

std::vector<std::pair<std::string, std::string>> SplitPairs(const std::string& text,
                                                            const std::string& separators,
                                                            const std::string& what) {
  std::vector<std::pair<std::string, std::string>> out;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find_first_of(separators, pos);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(pos, end - pos);
    if (!item.empty()) {
      const size_t eq = item.find('=');
      if (eq == std::string::npos || eq == 0) {
        throw Error(ErrorCode::kConfig,
                    "synthetic: " + what + ": expected key=value, got '" + item + "'");
      }
      out.emplace_back(item.substr(0, eq), item.substr(eq + 1));
    }
    pos = end + 1;
  }
  return out;
}

// Parameters whose declared default means "the scenario's own value".
constexpr double kScenarioDefault = -1.0;

class SyntheticSource : public stereobench::Source {
 public:
  SyntheticSource(const stereobench::ParamValues& params, const stereobench::HostServices& host)
      : params_(params), host_(host) {}

  void Open(const std::string& location) override {
    std::string scenario = location;
    std::string query;
    const size_t q = location.find('?');
    if (q != std::string::npos) {
      scenario = location.substr(0, q);
      query = location.substr(q + 1);
    }
    if (scenario.empty()) scenario = "straight";
    const auto query_pairs = SplitPairs(query, "&", "location query");
    // The seed decides the scenario defaults, so find it first (the query wins over params).
    ds::SyntheticOptions probe;
    ds::SetSyntheticOption("seed", std::to_string(params_.GetInt("seed")), &probe);
    for (const auto& [k, v] : query_pairs) {
      if (k == "seed") ds::SetSyntheticOption("seed", v, &probe);
    }
    ds::SyntheticOptions options = ds::ScenarioDefaults(scenario, probe.seed);
    // 0 and -1 leave the scenario's value (lab-wall has the thesis's optics).
    for (const char* name : {"frames", "width", "height"}) {
      const int64_t v = params_.GetInt(name);
      if (v > 0) ds::SetSyntheticOption(name, std::to_string(v), &options);
    }
    for (const char* name :
         {"fps", "baseline_m", "hfov_deg", "image_noise_sigma", "blur_sigma_px", "exposure_change",
          "tick_noise_sigma", "slip_left", "slip_right", "scale_error", "slip_event_rate_hz",
          "speed_m_per_s", "camera_height_m"}) {
      const double v = params_.GetDouble(name);
      if (v != kScenarioDefault) ds::SetSyntheticOption(name, FormatDouble(v), &options);
    }
    for (const auto& [k, v] : SplitPairs(params_.GetString("options"), ",;", "options")) {
      ds::SetSyntheticOption(k, v, &options);
    }
    for (const auto& [k, v] : query_pairs) ds::SetSyntheticOption(k, v, &options);
    ds::ValidateSyntheticOptions(options);

    std::string cache_root = params_.GetString("cache_dir");
    if (cache_root.empty()) cache_root = ds::DefaultSyntheticCacheDir();
    bool generated = false;
    const std::string dir = ds::EnsureSyntheticSequence(options, cache_root, &generated);
    host_.Info(std::string("synthetic: ") + (generated ? "generated " : "cached ") +
               ds::SyntheticSequenceName(options) + " in " + dir);
    ds::NativeReadOptions read_options;
    read_options.on_error = stereobench::datasets::OnError::kFail;
    player_ = std::make_unique<ds::NativePlayer>(dir, read_options);
    stereobench::SequenceInfo* info = player_->mutable_info();
    info->name = ds::SyntheticSequenceName(options);
    info->metadata["dataset"] = "synthetic:" + location;
    info->metadata["scenario"] = options.scenario;
    info->metadata["seed"] = std::to_string(options.seed);
    info->metadata["generator_version"] = std::to_string(ds::kSyntheticGeneratorVersion);
    info->metadata["cache_key"] = ds::SyntheticCacheKey(options);
    if (params_.GetBool("groundtruth_depth")) {
      // The true depth of every left image, rendered from the same world and poses as the
      // sequence (the generator's plan is deterministic in the options).
      plan_ = std::make_unique<ds::ScenarioPlan>(ds::BuildScenario(options));
      const stereobench::StereoCalibration calib = ds::SyntheticCalibration(options);
      robot_from_cam_ = calib.robot_from_cam;
      renderer_ = std::make_unique<ds::SyntheticRenderer>(calib.rectified, options);
      info->metadata["groundtruth_depth"] =
          "rendered from the scenario's world at each frame's "
          "true pose (left camera z-depth)";
    }
  }

  const stereobench::SequenceInfo& Info() const override { return Player().Info(); }
  bool Next(stereobench::SourceFrame* out) override {
    if (!Player().Next(out)) return false;
    out->left_depth_gt.release();
    if (renderer_) {
      const Eigen::Isometry3d world_from_cam =
          ds::PlanPoseAt(*plan_, out->frame.t_ns) * robot_from_cam_;
      cv::Mat depth;
      renderer_->Render(plan_->world, world_from_cam, 1.0, 0, &scratch_, &depth);
      out->left_depth_gt = depth;
    }
    return true;
  }

 private:
  static std::string FormatDouble(double v) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.17g", v);
    return buf;
  }

  ds::NativePlayer& Player() const {
    if (!player_) throw Error(ErrorCode::kInternal, "synthetic: Open() was not called");
    return *player_;
  }

  stereobench::ParamValues params_;
  stereobench::HostServices host_;
  std::unique_ptr<ds::NativePlayer> player_;
  // With groundtruth_depth: the scenario and a renderer for the true depth.
  std::unique_ptr<ds::ScenarioPlan> plan_;
  std::unique_ptr<ds::SyntheticRenderer> renderer_;
  Eigen::Isometry3d robot_from_cam_ = Eigen::Isometry3d::Identity();
  cv::Mat scratch_;
};

const StereobenchParamSpec kParams[] = {
    stereobench::IntParam("seed", 1, 0, 2147483647, "",
                          "scenario seed: textures, layout details and encoder errors"),
    stereobench::IntParam("frames", 0, 0, 10000000, "", "number of frames; 0 = whole scenario"),
    stereobench::IntParam("width", 0, 0, 16384, "px",
                          "image width; 0 = scenario default (640; lab-wall 384)"),
    stereobench::IntParam("height", 0, 0, 16384, "px",
                          "image height; 0 = scenario default (480; lab-wall 288)"),
    stereobench::DoubleParam("fps", kScenarioDefault, -1, 1000, "Hz",
                             "camera rate; -1 = scenario default (10)"),
    stereobench::DoubleParam("baseline_m", kScenarioDefault, -1, 10, "m",
                             "stereo baseline; -1 = scenario default (0.12; lab-wall 0.252)"),
    stereobench::DoubleParam("hfov_deg", kScenarioDefault, -1, 170, "deg",
                             "horizontal field of view; -1 = scenario default (60; lab-wall "
                             "21.9)"),
    stereobench::DoubleParam("image_noise_sigma", kScenarioDefault, -1, 100, "gray levels",
                             "additive image noise; -1 = scenario default (1)"),
    stereobench::DoubleParam("blur_sigma_px", kScenarioDefault, -1, 20, "px",
                             "Gaussian blur; -1 = scenario default (none)"),
    stereobench::DoubleParam("exposure_change", kScenarioDefault, -1, 0.9, "",
                             "relative amplitude of a slow exposure drift; -1 = scenario default"),
    stereobench::DoubleParam("tick_noise_sigma", kScenarioDefault, -1, 1e6, "ticks",
                             "encoder noise per sample and wheel; -1 = scenario default"),
    stereobench::DoubleParam("slip_left", kScenarioDefault, -1, 10, "",
                             "proportional slip of the left wheel (0.02 = 2%); -1 = scenario "
                             "default"),
    stereobench::DoubleParam("slip_right", kScenarioDefault, -1, 10, "",
                             "proportional slip of the right wheel; -1 = scenario default"),
    stereobench::DoubleParam("scale_error", kScenarioDefault, -1, 10, "",
                             "common wheel-radius error (0.01 = 1%); -1 = scenario default"),
    stereobench::DoubleParam("slip_event_rate_hz", kScenarioDefault, -1, 100, "1/s",
                             "rate of sudden slip events; -1 = scenario default"),
    stereobench::DoubleParam("speed_m_per_s", kScenarioDefault, -1, 40, "m/s",
                             "cruise speed; -1 = scenario default"),
    stereobench::DoubleParam("camera_height_m", kScenarioDefault, -1, 2.5, "m",
                             "camera height above the floor; -1 = scenario default"),
    stereobench::StringParam("options", "",
                             "any other generator option as key=value[,key=value] (see "
                             "`stereobench dataset synth --list-options`)"),
    stereobench::BoolParam("groundtruth_depth", false,
                           "render each left image's true depth too, so that a run writes its "
                           "features' true 3D positions (feature_truth.csv)"),
    stereobench::StringParam("cache_dir", "",
                             "cache root; empty = $STEREOBENCH_CACHE_DIR, $XDG_CACHE_HOME/"
                             "stereobench or ~/.cache/stereobench"),
};

}  // namespace

STEREOBENCH_REGISTER_PLUGIN(SyntheticSource, "synthetic", "1.0.0",
                            "synthetic textured indoor world rendered by ray casting, "
                            "differential-drive encoders with noise/slip/bias, exact ground truth",
                            kParams, SB_FLAG_NONE)
