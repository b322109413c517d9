// Options of the synthetic generator: the random number generator, the per-scenario defaults,
// setting fields by name and the cache key.
#include "stereobench/datasets/synthetic.h"
#include "stereobench/error.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace stereobench {
namespace datasets {
namespace {

uint64_t SplitMix64(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

// The thesis's camera model (its section on the stereo match): Fku = 1939.53 px for the
// 752-pixel-wide camera frame; features are detected in the 384x288 images saved to disk.
constexpr double kThesisFkuPx = 1939.53;
constexpr double kThesisCameraWidthPx = 752.0;
constexpr int kThesisImageWidthPx = 384;
constexpr int kThesisImageHeightPx = 288;
constexpr double kThesisBaselineM = 0.252;   // Ii = 25.2 cm
constexpr double kThesisHeadHeightM = 0.79;  // Hh = 79 cm

// The horizontal field of view that gives f = Fku * 384 / 752 = 990.4 px at 384 px.
double ThesisHfovDeg() {
  const double f_px = kThesisFkuPx * kThesisImageWidthPx / kThesisCameraWidthPx;
  return 2.0 * std::atan(0.5 * kThesisImageWidthPx / f_px) * 180.0 / M_PI;
}

// One option field: its name, where it lives, its range and doc (for messages).
struct Field {
  const char* name;
  enum Type { kDouble, kInt, kU64, kString } type;
  double SyntheticOptions::*d = nullptr;
  int SyntheticOptions::*i = nullptr;
  double min_value = -1e300;
  double max_value = 1e300;
  bool min_exclusive = false;
  // Added after generator version 2: listed in SyntheticOptionValues (metadata, cache key) only
  // when it differs from SyntheticOptions' default, so older scenarios keep their cache keys.
  bool listed_when_set = false;
};

const std::vector<Field>& Fields() {
  using O = SyntheticOptions;
  static const std::vector<Field> kFields = {
      {"scenario", Field::kString},
      {"seed", Field::kU64},
      {"frames", Field::kInt, nullptr, &O::frames, 0, 1e7},
      {"width", Field::kInt, nullptr, &O::width, 16, 16384},
      {"height", Field::kInt, nullptr, &O::height, 16, 16384},
      {"hfov_deg", Field::kDouble, &O::hfov_deg, nullptr, 1, 170, true},
      {"baseline_m", Field::kDouble, &O::baseline_m, nullptr, 0, 10, true},
      {"fps", Field::kDouble, &O::fps, nullptr, 0, 1000, true},
      {"camera_height_m", Field::kDouble, &O::camera_height_m, nullptr, 0.05, 2.5},
      {"image_noise_sigma", Field::kDouble, &O::image_noise_sigma, nullptr, 0, 100},
      {"blur_sigma_px", Field::kDouble, &O::blur_sigma_px, nullptr, 0, 20},
      {"exposure_change", Field::kDouble, &O::exposure_change, nullptr, 0, 0.9},
      {"texel_m", Field::kDouble, &O::texel_m, nullptr, 0, 1, true},
      {"wheel_radius_m", Field::kDouble, &O::wheel_radius_m, nullptr, 0, 10, true},
      {"wheel_base_m", Field::kDouble, &O::wheel_base_m, nullptr, 0, 10, true},
      {"ticks_per_rev", Field::kDouble, &O::ticks_per_rev, nullptr, 0, 1e9, true},
      {"odometry_hz", Field::kDouble, &O::odometry_hz, nullptr, 0, 10000, true},
      // Up to 40 m/s (was 10; a range, not a value: no sequence changes).
      {"speed_m_per_s", Field::kDouble, &O::speed_m_per_s, nullptr, 0, 40, true},
      {"tick_noise_sigma", Field::kDouble, &O::tick_noise_sigma, nullptr, 0, 1e6},
      {"slip_left", Field::kDouble, &O::slip_left, nullptr, -0.9, 10},
      {"slip_right", Field::kDouble, &O::slip_right, nullptr, -0.9, 10},
      {"scale_error", Field::kDouble, &O::scale_error, nullptr, -0.9, 10},
      {"bias_left_ticks_per_s", Field::kDouble, &O::bias_left_ticks_per_s, nullptr, -1e6, 1e6},
      {"bias_right_ticks_per_s", Field::kDouble, &O::bias_right_ticks_per_s, nullptr, -1e6, 1e6},
      {"slip_event_rate_hz", Field::kDouble, &O::slip_event_rate_hz, nullptr, 0, 100},
      {"slip_event_m", Field::kDouble, &O::slip_event_m, nullptr, 0, 10},
      {"terrain_amplitude_m", Field::kDouble, &O::terrain_amplitude_m, nullptr, 0, 2, false, true},
      {"terrain_wavelength_m", Field::kDouble, &O::terrain_wavelength_m, nullptr, 0.5, 1000, false,
       true},
      {"shake_deg", Field::kDouble, &O::shake_deg, nullptr, 0, 5, false, true},
      {"texture_contrast", Field::kDouble, &O::texture_contrast, nullptr, 0, 1, true, true},
      {"encoders", Field::kInt, nullptr, &O::encoders, 0, 1, false, true},
  };
  return kFields;
}

std::string FieldNames() {
  std::string names;
  for (const Field& f : Fields()) names += (names.empty() ? "" : ", ") + std::string(f.name);
  return names;
}

// Shortest text that parses back to the same double.
std::string ExactDouble(double v) {
  char buf[64];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string Range(const Field& f) {
  return std::string(f.min_exclusive ? "(" : "[") + ExactDouble(f.min_value) + ", " +
         ExactDouble(f.max_value) + "]";
}

void CheckRange(const Field& f, double v) {
  const bool low = f.min_exclusive ? !(v > f.min_value) : !(v >= f.min_value);
  if (low || !(v <= f.max_value)) {
    throw Error(ErrorCode::kConfig,
                std::string(f.name) + " = " + ExactDouble(v) + ", must be in " + Range(f));
  }
}

}  // namespace

Rng::Rng(uint64_t seed) {
  uint64_t state = seed;
  for (uint64_t& s : s_) s = SplitMix64(&state);
}

uint64_t Rng::NextU64() {
  const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = Rotl(s_[3], 45);
  return result;
}

double Rng::Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

int Rng::UniformInt(int n) {
  return static_cast<int>((NextU64() >> 33) % static_cast<uint64_t>(n));
}

double Rng::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  do {
    u = 2.0 * Uniform() - 1.0;
    v = 2.0 * Uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

std::vector<std::string> ScenarioNames() {
  return {"straight", "lab-wall", "loop", "corridor", "road-bend", "rough-road"};
}

SyntheticOptions ScenarioDefaults(const std::string& scenario, uint64_t seed) {
  SyntheticOptions o;
  o.scenario = scenario;
  o.seed = seed;
  // The encoder errors are drawn from their own stream so that they do not shift when the
  // texture generation changes.
  Rng rng(seed * 0x2545F4914F6CDD1DULL + 17);
  if (scenario == "straight") {
    // The feature-map paper's five straight runs: ~4 m in 100 frames. The encoders' faults follow
    // the paper's Encoder column (Table 1): hundreds of mm along the travel, a few mm across.
    // Seeds 1-5 are its experiments 1-5: both wheels over-count by the experiment's Max along
    // the travel (903, 617, 652, 1434, 548 mm) over the 4 m run, so the encoder track ends that
    // far ahead; other seeds draw a scale error in the same range. Across, a 0.03 % differential
    // (the left wheel counting more) turns the track right by about 6 mm over the run: the
    // paper's -2/-3 mm average and 0-2 mm maximum. No slip events (one would throw the heading,
    // hence the lateral error, centimetres off).
    o.speed_m_per_s = 0.4;
    const double kPaperEncoderMaxM[5] = {0.903, 0.617, 0.652, 1.434, 0.548};
    const double kRunM = 4.0;
    const double forward_error = seed >= 1 && seed <= 5 ? kPaperEncoderMaxM[seed - 1] / kRunM
                                                        : rng.Uniform(0.548, 1.434) / kRunM;
    o.scale_error = forward_error;
    o.slip_left = 0.00015;
    o.slip_right = -0.00015;
    // Counting noise 0.1 tick a sample: at 1 tick the heading's random walk alone moved the track
    // 2-4 cm sideways over the run, ten times the paper's lateral error.
    o.tick_noise_sigma = 0.1;
    o.slip_event_rate_hz = 0.0;
    o.slip_event_m = 0.0;
  } else if (scenario == "lab-wall") {
    // The thesis's lab experiment: the encoder errors are scripted per step from its Table 2
    // (see BuildScenario), so only counting noise remains here.
    o.speed_m_per_s = 0.25;
    o.tick_noise_sigma = 0.1;
    // The thesis's optics and mounting, on a fixed rig in place of its active head (pan, tilt and
    // vergence held at zero, optical axes parallel and horizontal): features are found in the
    // 384x288 images it stores (its 752x582 camera frames reduced), with its calibration
    // Fku = 1939.53 px at 752 px, i.e. f = 1939.53 * 384 / 752 = 990.4 px and a horizontal field of
    // view of 2 atan(192 / 990.4) = 21.9 deg; inter-ocular separation Ii = 25.2 cm; head centre
    // Hh = 79 cm above the ground.
    o.width = kThesisImageWidthPx;
    o.height = kThesisImageHeightPx;
    o.hfov_deg = ThesisHfovDeg();
    o.baseline_m = kThesisBaselineM;
    o.camera_height_m = kThesisHeadHeightM;
  } else if (scenario == "loop") {
    o.speed_m_per_s = 0.5;
    o.slip_left = rng.Uniform(0.0, 0.004);
    o.slip_right = rng.Uniform(0.0, 0.004);
    o.scale_error = rng.Uniform(-0.02, 0.02);
    o.tick_noise_sigma = 1.0;
    o.slip_event_rate_hz = 0.05;
  } else if (scenario == "corridor") {
    o.speed_m_per_s = 0.8;
    o.slip_left = rng.Uniform(0.0, 0.004);
    o.slip_right = rng.Uniform(0.0, 0.004);
    o.scale_error = rng.Uniform(-0.02, 0.02);
    o.tick_noise_sigma = 1.0;
    o.slip_event_rate_hz = 0.05;
  } else if (scenario == "road-bend" || scenario == "rough-road") {
    // A car-like run at road speed with KITTI-like optics (issue #16): 1241x376, f = 718 px
    // (horizontal field of view 2 atan(620.5 / 718) = 81.68 deg), baseline 0.54 m, camera 1.65 m
    // above the road, 10 m/s at 10 Hz (1 m a frame) through a 90-degree left bend of radius
    // 20 m (2.9 degrees a frame). Textures are coarser than indoors (5 cm texels): the scene is
    // seen from 5-60 m.
    o.width = 1241;
    o.height = 376;
    o.hfov_deg = 81.68;
    o.baseline_m = 0.54;
    o.camera_height_m = 1.65;
    o.speed_m_per_s = 10.0;
    o.texel_m = 0.05;
    o.wheel_radius_m = 0.3;
    o.wheel_base_m = 1.6;
    o.slip_left = rng.Uniform(0.0, 0.004);
    o.slip_right = rng.Uniform(0.0, 0.004);
    o.scale_error = rng.Uniform(-0.02, 0.02);
    o.tick_noise_sigma = 1.0;
    o.slip_event_rate_hz = 0.05;
    if (scenario == "rough-road") {
      // The road-bend's street and optics driven faster over uneven ground (issue #16: fast
      // turns and moving cameras on uneven ground): 12 m/s at 10 Hz (1.2 m a frame) through a
      // 90-degree bend of radius 23 m (2.9 degrees a frame), over bumps of 8 cm (and 4.8 cm)
      // with wavelengths of 14 m (and 9.8 m): the robot's height varies by up to +-13 cm, its
      // pitch and roll by up to about 3.5 degrees and by up to about 2 degrees a frame, and the
      // camera mount shakes by 0.1 degree.
      o.speed_m_per_s = 12.0;
      o.terrain_amplitude_m = 0.08;
      o.terrain_wavelength_m = 14.0;
      o.shake_deg = 0.1;
    }
  } else {
    std::string names;
    for (const std::string& n : ScenarioNames()) names += (names.empty() ? "" : ", ") + n;
    throw Error(ErrorCode::kConfig,
                "scenario: unknown scenario '" + scenario + "', expected one of " + names);
  }
  return o;
}

void SetSyntheticOption(const std::string& name, const std::string& text,
                        SyntheticOptions* options) {
  for (const Field& f : Fields()) {
    if (name != f.name) continue;
    if (f.type == Field::kString) {
      options->scenario = text;
      return;
    }
    char* end = nullptr;
    errno = 0;
    if (f.type == Field::kU64) {
      const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
      if (text.empty() || text[0] == '-' || *end != '\0' || errno != 0) {
        throw Error(ErrorCode::kConfig,
                    name + ": expected a non-negative integer, got '" + text + "'");
      }
      options->seed = v;
      return;
    }
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || errno != 0 || !std::isfinite(v)) {
      throw Error(ErrorCode::kConfig,
                  name + ": expected a number in " + Range(f) + ", got '" + text + "'");
    }
    if (f.type == Field::kInt && v != std::floor(v)) {
      throw Error(ErrorCode::kConfig,
                  name + ": expected an integer in " + Range(f) + ", got '" + text + "'");
    }
    CheckRange(f, v);
    if (f.type == Field::kInt) {
      options->*f.i = static_cast<int>(v);
    } else {
      options->*f.d = v;
    }
    return;
  }
  throw Error(ErrorCode::kConfig,
              "unknown generator option '" + name + "', expected one of " + FieldNames());
}

std::vector<std::pair<std::string, std::string>> SyntheticOptionValues(
    const SyntheticOptions& options) {
  std::vector<std::pair<std::string, std::string>> out;
  static const SyntheticOptions kDefaults;
  for (const Field& f : Fields()) {
    if (f.listed_when_set) {
      if (f.type == Field::kInt && options.*f.i == kDefaults.*f.i) continue;
      if (f.type == Field::kDouble && options.*f.d == kDefaults.*f.d) continue;
    }
    switch (f.type) {
      case Field::kString:
        out.emplace_back(f.name, options.scenario);
        break;
      case Field::kU64:
        out.emplace_back(f.name, std::to_string(options.seed));
        break;
      case Field::kInt:
        out.emplace_back(f.name, std::to_string(options.*f.i));
        break;
      case Field::kDouble:
        out.emplace_back(f.name, ExactDouble(options.*f.d));
        break;
    }
  }
  return out;
}

void ValidateSyntheticOptions(const SyntheticOptions& options) {
  ScenarioDefaults(options.scenario, options.seed);  // throws for an unknown scenario
  for (const Field& f : Fields()) {
    if (f.type == Field::kInt) CheckRange(f, options.*f.i);
    if (f.type == Field::kDouble) CheckRange(f, options.*f.d);
  }
}

StereoCalibration SyntheticCalibration(const SyntheticOptions& options) {
  StereoCalibration calib;
  PinholeStereo& r = calib.rectified;
  r.width = options.width;
  r.height = options.height;
  r.fx = 0.5 * options.width / std::tan(0.5 * options.hfov_deg * M_PI / 180.0);
  r.fy = r.fx;  // square pixels
  // Pixel centres at integer coordinates: the optical axis passes through the image centre.
  r.cx = 0.5 * (options.width - 1);
  r.cy = 0.5 * (options.height - 1);
  r.baseline_m = options.baseline_m;
  calib.robot_from_cam = StereoCalibration::ForwardLookingRobotFromCam(options.camera_height_m);
  return calib;
}

RobotModel SyntheticRobot(const SyntheticOptions& options) {
  RobotModel robot;
  robot.wheel_radius_m = options.wheel_radius_m;
  robot.wheel_base_m = options.wheel_base_m;
  robot.ticks_per_rev = options.ticks_per_rev;
  return robot;
}

std::string SyntheticSequenceName(const SyntheticOptions& options) {
  return options.scenario + "-seed" + std::to_string(options.seed);
}

std::string SyntheticCacheKey(const SyntheticOptions& options) {
  // FNV-1a over "generator version; name=value; ..." (stable, no dependency on std::hash).
  std::string text = "stereobench-synthetic v" + std::to_string(kSyntheticGeneratorVersion);
  for (const auto& [name, value] : SyntheticOptionValues(options)) {
    text += ";" + name + "=" + value;
  }
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace datasets
}  // namespace stereobench
