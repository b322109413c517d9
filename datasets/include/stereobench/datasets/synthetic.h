// The synthetic sequence generator: a textured indoor world (walls, floor, ceiling, boxes made of
// axis-aligned rectangles) rendered on the CPU by ray casting into a rectified stereo pair, a
// differential-drive robot whose encoders carry noise, slip, scale error and bias, and exact
// ground truth. Everything is deterministic: the same options and seed give byte-identical files
// (the generator has its own random number generator and normal sampler).
//
// Typical use:
//
//   stereobench::datasets::SyntheticOptions options =
//       stereobench::datasets::ScenarioDefaults("straight", /*seed=*/1);
//   stereobench::datasets::SetSyntheticOption("frames", "20", &options);
//   stereobench::datasets::GenerateSequence(options, "/tmp/straight-seed1");
//
// The result is a directory in the native format (native_format.h, datasets/README.md).
#ifndef STEREOBENCH_DATASETS_SYNTHETIC_H_
#define STEREOBENCH_DATASETS_SYNTHETIC_H_

#include "stereobench/types.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace stereobench {
namespace datasets {

// Bumped whenever a change makes the generator write different files for the same options; it is
// part of the cache key of the `synthetic` source.
constexpr int kSyntheticGeneratorVersion = 2;

// xoshiro256** seeded through splitmix64, with its own uniform and normal samplers, so that the
// sequences do not depend on the standard library's distributions (which differ across
// implementations).
class Rng {
 public:
  explicit Rng(uint64_t seed);
  uint64_t NextU64();
  // Uniform in [0, 1).
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0.
  int UniformInt(int n);
  // Standard normal (Marsaglia's polar method).
  double Normal();

 private:
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// Every knob of the generator. ScenarioDefaults() fills the scenario's values; each field can be
// overridden by name with SetSyntheticOption() (the names are the field names, as on the command
// line: --hfov_deg 70).
struct SyntheticOptions {
  std::string scenario = "straight";  // straight | lab-wall | loop | corridor | road-bend |
                                      // rough-road
  uint64_t seed = 1;                  // selects textures, layout details and encoder errors
  int frames = 0;                     // number of stereo frames; 0 = the whole scenario

  // Camera (rectified pinhole stereo, camera mounted with ForwardLookingRobotFromCam()).
  int width = 640;                 // px, >= 16
  int height = 480;                // px, >= 16
  double hfov_deg = 60.0;          // horizontal field of view, deg, in (1, 170)
  double baseline_m = 0.12;        // m, > 0
  double fps = 10.0;               // camera rate, Hz, > 0 (frame times of moving scenarios)
  double camera_height_m = 0.5;    // height of the camera above the floor, m
  double image_noise_sigma = 1.0;  // additive Gaussian noise, gray levels (0..255 scale), >= 0
  double blur_sigma_px = 0.0;      // Gaussian blur of both images, px, >= 0 (0 = none)
  double exposure_change = 0.0;    // relative amplitude of a slow exposure drift (0.1 = +-10%)
  double texel_m = 0.01;           // texture resolution on surfaces, m per texel, > 0

  // Differential-drive robot.
  double wheel_radius_m = 0.1;    // m, > 0
  double wheel_base_m = 0.4;      // m, > 0
  double ticks_per_rev = 4096.0;  // encoder ticks per wheel revolution, > 0
  double odometry_hz = 50.0;      // encoder sampling rate, Hz, > 0
  double speed_m_per_s = 0.4;     // cruise speed of moving scenarios, m/s, > 0

  // Encoder errors: what the encoders count beyond the true wheel travel. Noise and bias apply
  // only while a wheel turns.
  double tick_noise_sigma = 0.5;  // Gaussian noise per sample and wheel, ticks, >= 0
  double slip_left = 0.0;         // proportional slip of the left wheel (0.02 = counts 2% more)
  double slip_right = 0.0;        // proportional slip of the right wheel
  double scale_error = 0.0;       // common wheel-radius error (0.01 = counts 1% more)
  double bias_left_ticks_per_s = 0.0;   // additive bias of the left wheel while it turns, ticks/s
  double bias_right_ticks_per_s = 0.0;  // additive bias of the right wheel, ticks/s
  double slip_event_rate_hz = 0.0;      // rate of sudden slip events (Poisson), 1/s, >= 0
  double slip_event_m = 0.02;           // mean extra travel counted by one wheel per event, m

  // Added after generator version 2. They are part of the sequence's parameters and cache key
  // only where they differ from these defaults, so that the sequences of the scenarios that
  // predate them (which leave them at the defaults) keep their files and cache keys.
  //
  // Uneven ground: the height of the ground under the robot is the sum of two oblique sine
  // waves (TerrainHeight), of amplitudes terrain_amplitude_m and 0.6 of it, wavelengths
  // terrain_wavelength_m and 0.7 of it; the robot's origin rides on it and its attitude follows
  // the ground's normal (pitch and roll), and the encoders count the travel along the slope.
  // The rendered floor stays the flat plane z = 0 (the renderer draws axis-aligned rectangles
  // only): the bumps move the cameras, not the drawn ground, which is off by at most 1.6 times
  // the amplitude under the robot.
  double terrain_amplitude_m = 0.0;    // m, >= 0 (0 = flat ground, planar motion)
  double terrain_wavelength_m = 14.0;  // m, > 0
  // Camera shake: a small rotation of the camera mount relative to the robot (two sines of
  // 2.3 and 3.7 Hz about the camera's x and y axes), seen by the images and not by the ground
  // truth (which stays the robot's pose).
  double shake_deg = 0.0;         // amplitude, deg, >= 0
  double texture_contrast = 1.0;  // scales every texture's deviation from mid-gray, in (0, 1]
  int encoders = 1;               // 1 = simulated wheel encoders; 0 = none (a vision-only sequence)
};

// The scenario names: "straight", "lab-wall", "loop", "corridor", "road-bend", "rough-road".
std::vector<std::string> ScenarioNames();

// The options of `scenario` for `seed`: scenario-specific encoder errors, speeds and frame count.
// Throws Error(kConfig) for an unknown scenario (listing the known ones).
SyntheticOptions ScenarioDefaults(const std::string& scenario, uint64_t seed);

// Sets the field `name` from text. Throws Error(kConfig) "name: expected ..., got 'text'" for an
// unknown name (listing the known ones) or a value that does not parse or is out of range.
void SetSyntheticOption(const std::string& name, const std::string& text,
                        SyntheticOptions* options);
// Every field as (name, value) in a fixed order, formatted so that they round-trip exactly; used
// for metadata.yaml and the cache key.
std::vector<std::pair<std::string, std::string>> SyntheticOptionValues(
    const SyntheticOptions& options);
// Throws Error(kConfig) naming the first field out of range.
void ValidateSyntheticOptions(const SyntheticOptions& options);

// The rectified calibration and robot model the options describe.
StereoCalibration SyntheticCalibration(const SyntheticOptions& options);
RobotModel SyntheticRobot(const SyntheticOptions& options);

// One axis-aligned textured rectangle: the plane coordinate[axis] = position, bounded in the two
// other axes (u = axis+1, v = axis+2, modulo 3).
struct WorldQuad {
  int axis = 0;                   // 0 = x, 1 = y, 2 = z (the plane's normal)
  double position = 0.0;          // m
  double u_min = 0, u_max = 0;    // m, along axis (axis+1)%3
  double v_min = 0, v_max = 0;    // m, along axis (axis+2)%3
  int texture = 0;                // index into SyntheticWorld::textures
  double texture_offset_u = 0.0;  // texels, so that quads sharing a texture look different
  double texture_offset_v = 0.0;
  float gain = 1.0f;  // brightness factor
};

// A mip-mapped 8-bit texture whose side is a power of two (it tiles).
struct MipTexture {
  std::vector<cv::Mat> levels;  // CV_8UC1, level 0 = full resolution
};

// The scene: rectangles and their textures.
struct SyntheticWorld {
  std::vector<WorldQuad> quads;
  std::vector<MipTexture> textures;
  double texel_m = 0.01;
};

// The robot's motion as constant-velocity pieces.
struct MotionSegment {
  double duration_s = 0.0;
  double v_m_per_s = 0.0;                 // forward speed
  double omega_rad_per_s = 0.0;           // yaw rate
  double lateral_m_per_s = 0.0;           // sideways skid (to the left), unseen by the encoders
  double encoder_scale = 1.0;             // scripted factor on the counted travel of both wheels
  double encoder_extra_dtheta_rad = 0.0;  // scripted heading error the encoders add over it
  // Scripted heading error the encoders count as a half sine over the segment, back to zero at
  // its end (amplitude, rad): a sideways drift of the integrated odometry without a lasting
  // heading error (the thesis's odometry, Table 2, drifts 7-25 cm sideways per 1 m step while
  // its heading changes by 0.3-0.5 deg).
  double encoder_wiggle_rad = 0.0;
};

// A scenario fully laid out: the world, the robot's path and the frame times.
struct ScenarioPlan {
  SyntheticWorld world;
  double start_x_m = 0.0, start_y_m = 0.0, start_theta_rad = 0.0;  // world_from_robot at t=0
  std::vector<MotionSegment> segments;
  std::vector<int64_t> frame_t_ns;  // increasing
  std::string description;          // one line for metadata.yaml
  // The uneven ground (SyntheticOptions::terrain_*); amplitude 0 = flat, planar motion.
  double terrain_amplitude_m = 0.0;
  double terrain_wavelength_m = 14.0;
};

// Builds the world and the path of options.scenario. Throws Error(kConfig) on bad options.
ScenarioPlan BuildScenario(const SyntheticOptions& options);

// Exact world_from_robot of the plan at time t (after the last segment the robot stands still).
// The segments give the horizontal path (x, y, heading); on uneven ground the origin is at the
// ground's height there and the robot's z axis is the ground's normal, its x axis the heading
// in the ground's tangent plane.
Eigen::Isometry3d PlanPoseAt(const ScenarioPlan& plan, int64_t t_ns);

// The ground's height (m) at (x, y) and its gradient (optional), 0 on flat ground.
double TerrainHeight(const ScenarioPlan& plan, double x, double y,
                     Eigen::Vector2d* gradient = nullptr);

// The camera mount's shake at time t (a rotation, cam_nominal_from_cam; identity when
// options.shake_deg is 0).
Eigen::Isometry3d CameraShake(const SyntheticOptions& options, int64_t t_ns);

// Encoder samples at options.odometry_hz from t = 0 to `until_t_ns` inclusive, with the error
// model of `options` (and the segments' scripted errors) applied. On uneven ground both wheels
// count the travel along the slope under the robot's origin (the horizontal travel times
// sqrt(1 + slope^2), the slope along the heading), so that dead reckoning sees the 3D arc.
std::vector<WheelOdometrySample> SimulateEncoders(const ScenarioPlan& plan,
                                                  const SyntheticOptions& options,
                                                  int64_t until_t_ns);

// Ray-casting renderer of a SyntheticWorld. Keeps its buffers between calls: render many frames
// with one renderer; not thread-safe.
class SyntheticRenderer {
 public:
  SyntheticRenderer(const PinholeStereo& camera, const SyntheticOptions& options);
  ~SyntheticRenderer();
  SyntheticRenderer(const SyntheticRenderer&) = delete;
  SyntheticRenderer& operator=(const SyntheticRenderer&) = delete;

  // Renders the view of a camera at `world_from_cam` (camera x right, y down, z forward) into
  // `image` (CV_8UC1, allocated when needed). `gain` scales the exposure; `noise_seed` selects the
  // image noise. When `depth` is non-null it receives the z-depth in the camera frame (CV_32FC1,
  // m; 0 where nothing was hit).
  void Render(const SyntheticWorld& world, const Eigen::Isometry3d& world_from_cam, double gain,
              uint64_t noise_seed, cv::Mat* image, cv::Mat* depth = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct GenerateStats {
  int frames = 0;
  double seconds = 0.0;         // total wall time
  double render_seconds = 0.0;  // of which rendering (without PNG encoding and writing)
  // Process CPU time over the whole call: the single-core cost (the generator runs on one
  // thread), unaffected by other processes competing for the CPU.
  double cpu_seconds = 0.0;
};

// Renders the sequence of `options` into `out_dir` (created; must not hold a sequence already)
// in the native format. Throws Error(kConfig) on bad options, Error(kIo) when writing fails.
GenerateStats GenerateSequence(const SyntheticOptions& options, const std::string& out_dir);

// "straight-seed1": the sequence name used by the synthetic source.
std::string SyntheticSequenceName(const SyntheticOptions& options);
// Hex digest identifying the files GenerateSequence writes for `options` (every option and the
// generator version): the synthetic source's cache key.
std::string SyntheticCacheKey(const SyntheticOptions& options);

// The cache root of generated sequences: $STEREOBENCH_CACHE_DIR, else
// $XDG_CACHE_HOME/stereobench, else ~/.cache/stereobench (else /tmp/stereobench-cache).
std::string DefaultSyntheticCacheDir();

// The directory of the sequence of `options` under `cache_root`
// (<cache_root>/synthetic/<name>-<cache key>), generating it first when it is not there. The
// sequence is generated into a temporary sibling directory and renamed into place when complete,
// so concurrent or killed runs never see half a sequence. Generations of one sequence are also
// serialized by a lock (<cache_root>/locks/<name>-<cache key>.lock, flock(2)): a process that
// finds another generating it waits and uses the result, so each sequence is rendered once even
// when several processes or Slurm array tasks want it at once (and where locks are unavailable
// the rename still decides: the loser uses the winner's result). `generated` (optional) tells
// whether this call rendered it.
std::string EnsureSyntheticSequence(const SyntheticOptions& options, const std::string& cache_root,
                                    bool* generated = nullptr);

}  // namespace datasets
}  // namespace stereobench

#endif  // STEREOBENCH_DATASETS_SYNTHETIC_H_
