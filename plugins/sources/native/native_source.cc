// The `native` source plugin: location = the sequence directory. NativePlayer fills
// SourceFrame::odometry from odometry.csv, or SourceFrame::pose_odometry (and
// SequenceInfo::has_pose_odometry) from odometry_pose.csv.
#include "stereobench/datasets/native_format.h"
#include "stereobench/plugin.h"

#include <memory>
#include <optional>

namespace {

using stereobench::Error;
using stereobench::ErrorCode;
namespace ds = stereobench::datasets;

class NativeSource : public stereobench::Source {
 public:
  NativeSource(const stereobench::ParamValues& params, const stereobench::HostServices& host)
      : host_(host) {
    options_.on_error = ds::ParseOnError(params.GetString("on_error"));
    options_.check_images = params.GetBool("check_images");
  }

  void Open(const std::string& location) override {
    if (location.empty()) {
      throw Error(ErrorCode::kConfig,
                  "native: expected a sequence directory, e.g. native:/data/run1");
    }
    player_ = std::make_unique<ds::NativePlayer>(location, options_);
    for (const std::string& s : player_->reader().skipped()) host_.Warn("native: " + s);
  }

  const stereobench::SequenceInfo& Info() const override { return Player().Info(); }

  bool Next(stereobench::SourceFrame* out) override { return Player().Next(out); }

  std::vector<std::string> Skipped() const override {
    return player_ ? player_->Skipped() : std::vector<std::string>{};
  }

 private:
  ds::NativePlayer& Player() const {
    if (!player_) throw Error(ErrorCode::kInternal, "native: Open() was not called");
    return *player_;
  }

  stereobench::HostServices host_;
  ds::NativeReadOptions options_;
  std::unique_ptr<ds::NativePlayer> player_;
};

const StereobenchParamSpec kParams[] = {
    stereobench::EnumParam("on_error", "fail", "fail,skip",
                           "bad frame: fail with file:line, or skip it and record the reason"),
    stereobench::BoolParam("check_images", true,
                           "check at open that every image exists and has the calibrated size"),
};

}  // namespace

STEREOBENCH_REGISTER_PLUGIN(NativeSource, "native", "1.0.0",
                            "stereo frames, odometry (encoder ticks or odometry poses) and "
                            "ground truth in stereobench's native format (calib.yaml, "
                            "frames.csv, odometry.csv or odometry_pose.csv, groundtruth.csv)",
                            kParams, SB_FLAG_NONE)
