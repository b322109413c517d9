// calib.yaml, robot.yaml and metadata.yaml of the native format (datasets/native_format.h): every
// input goes through all three parsers. Properties: an accepted calibration or robot model is
// written back (CalibrationToYaml, RobotToYaml) as text that parses to the same values.
#include "fuzz_util.h"
#include "stereobench/datasets/native_format.h"
#include "stereobench/error.h"

#include <cstddef>
#include <cstdint>
#include <string>

namespace sd = stereobench::datasets;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const stereobench::StereoCalibration c = sd::ParseCalibrationYaml(text, "calib.yaml");
    SB_FUZZ_CHECK(c.rectified.fx > 0 && c.rectified.baseline_m > 0);
    const std::string yaml = sd::CalibrationToYaml(c);
    try {
      const stereobench::StereoCalibration again = sd::ParseCalibrationYaml(yaml, "again.yaml");
      SB_FUZZ_CHECK(again.rectified.fx == c.rectified.fx);
      SB_FUZZ_CHECK(again.rectified.baseline_m == c.rectified.baseline_m);
      SB_FUZZ_CHECK(again.rectified.width == c.rectified.width);
      SB_FUZZ_CHECK(again.raw.has_value() == c.raw.has_value());
    } catch (const stereobench::Error& e) {
      std::fprintf(stderr, "CalibrationToYaml output does not parse back:\n%s\n%s\n", yaml.c_str(),
                   e.what());
      std::abort();
    }
  } catch (const stereobench::Error&) {
  }
  try {
    const stereobench::RobotModel r = sd::ParseRobotYaml(text, "robot.yaml");
    const std::string yaml = sd::RobotToYaml(r);
    try {
      const stereobench::RobotModel again = sd::ParseRobotYaml(yaml, "again.yaml");
      SB_FUZZ_CHECK(again.wheel_radius_m == r.wheel_radius_m);
      SB_FUZZ_CHECK(again.wheel_base_m == r.wheel_base_m);
      SB_FUZZ_CHECK(again.ticks_per_rev == r.ticks_per_rev);
    } catch (const stereobench::Error& e) {
      std::fprintf(stderr, "RobotToYaml output does not parse back:\n%s\n%s\n", yaml.c_str(),
                   e.what());
      std::abort();
    }
  } catch (const stereobench::Error&) {
  }
  try {
    (void)sd::ParseMetadataYaml(text, "metadata.yaml");
  } catch (const stereobench::Error&) {
  }
  return 0;
}
