// Procedural textures, the scenario layouts and paths, and the encoder simulation.
#include "stereobench/datasets/synthetic.h"
#include "stereobench/error.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace stereobench {
namespace datasets {
namespace {

constexpr int kTextureSize = 1024;  // texels; a power of two so that textures tile
constexpr double kStepS = 0.1;      // segment durations are multiples of this (camera/encoder grid)

enum TextureKind {
  kMixed = 0,       // noise, rectangles, checker patches, blobs and some flat patches
  kPoster = 1,      // dense high-contrast rectangles and blobs (the lab wall)
  kFloor = 2,       // tiles with grout lines and speckles
  kCeiling = 3,     // low-contrast noise with a few lamps
  kRepetitive = 4,  // one 128-texel motif repeated (corridor walls)
  kPlain = 5,       // almost uniform: the low-texture case
  kNumTextureKinds = 6,
};

// Tileable value noise with a lattice period of `period` texels, added to `img` with amplitude
// `amplitude` (gray levels, zero-mean).
void AddValueNoise(cv::Mat* img, int period, double amplitude, Rng* rng) {
  const int n = img->cols;
  const int g = std::max(1, n / period);
  std::vector<float> lattice(static_cast<size_t>(g) * g);
  for (float& v : lattice) v = static_cast<float>(rng->Uniform(-1.0, 1.0) * amplitude);
  std::vector<float> weight(period);
  for (int i = 0; i < period; ++i) {
    const float t = (i + 0.5f) / period;
    weight[i] = t * t * (3 - 2 * t);  // smoothstep
  }
  for (int y = 0; y < n; ++y) {
    const int gy0 = (y / period) % g, gy1 = (gy0 + 1) % g;
    const float wy = weight[y % period];
    float* row = img->ptr<float>(y);
    for (int x = 0; x < n; ++x) {
      const int gx0 = (x / period) % g, gx1 = (gx0 + 1) % g;
      const float wx = weight[x % period];
      const float a = lattice[gy0 * g + gx0], b = lattice[gy0 * g + gx1];
      const float c = lattice[gy1 * g + gx0], d = lattice[gy1 * g + gx1];
      row[x] += (a + (b - a) * wx) + ((c + (d - c) * wx) - (a + (b - a) * wx)) * wy;
    }
  }
}

// Draws with wrap-around so that shapes crossing an edge continue on the opposite side.
template <class DrawFn>
void DrawWrapped(int n, const cv::Rect& bounds, DrawFn draw) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const cv::Rect shifted = bounds + cv::Point(dx * n, dy * n);
      if ((shifted & cv::Rect(0, 0, n, n)).area() > 0) draw(cv::Point(dx * n, dy * n));
    }
  }
}

void RandomRectangles(cv::Mat* img, int count, int min_size, int max_size, double contrast,
                      Rng* rng) {
  const int n = img->cols;
  for (int i = 0; i < count; ++i) {
    const int w = min_size + rng->UniformInt(max_size - min_size + 1);
    const int h = min_size + rng->UniformInt(max_size - min_size + 1);
    const cv::Rect r(rng->UniformInt(n), rng->UniformInt(n), w, h);
    const double value = 128 + contrast * rng->Uniform(-1.0, 1.0);
    const bool outline = rng->Uniform() < 0.2;
    DrawWrapped(n, r, [&](cv::Point shift) {
      cv::rectangle(*img, r + shift, cv::Scalar(value), outline ? 3 : cv::FILLED, cv::LINE_8);
    });
  }
}

void CheckerPatches(cv::Mat* img, int count, Rng* rng) {
  const int n = img->cols;
  for (int i = 0; i < count; ++i) {
    const int cell = 6 + rng->UniformInt(14);
    const int cells = 3 + rng->UniformInt(5);
    const cv::Point origin(rng->UniformInt(n), rng->UniformInt(n));
    const double lo = rng->Uniform(20, 90), hi = rng->Uniform(170, 240);
    const cv::Rect bounds(origin.x, origin.y, cell * cells, cell * cells);
    DrawWrapped(n, bounds, [&](cv::Point shift) {
      for (int cy = 0; cy < cells; ++cy) {
        for (int cx = 0; cx < cells; ++cx) {
          const cv::Rect c(origin.x + cx * cell, origin.y + cy * cell, cell, cell);
          cv::rectangle(*img, c + shift, cv::Scalar(((cx + cy) & 1) ? hi : lo), cv::FILLED);
        }
      }
    });
  }
}

void Blobs(cv::Mat* img, int count, int min_radius, int max_radius, double contrast, Rng* rng) {
  const int n = img->cols;
  for (int i = 0; i < count; ++i) {
    const int radius = min_radius + rng->UniformInt(max_radius - min_radius + 1);
    const cv::Point c(rng->UniformInt(n), rng->UniformInt(n));
    const double value = 128 + contrast * rng->Uniform(-1.0, 1.0);
    const cv::Rect bounds(c.x - radius, c.y - radius, 2 * radius + 1, 2 * radius + 1);
    DrawWrapped(n, bounds, [&](cv::Point shift) {
      cv::circle(*img, c + shift, radius, cv::Scalar(value), cv::FILLED, cv::LINE_AA);
    });
  }
}

// Large flat patches: regions where neither corners nor descriptors find anything.
void FlatPatches(cv::Mat* img, int count, Rng* rng) {
  const int n = img->cols;
  for (int i = 0; i < count; ++i) {
    const int w = 80 + rng->UniformInt(160), h = 80 + rng->UniformInt(160);
    const cv::Rect r(rng->UniformInt(n), rng->UniformInt(n), w, h);
    const double value = rng->Uniform(90, 170);
    DrawWrapped(n, r, [&](cv::Point shift) {
      cv::rectangle(*img, r + shift, cv::Scalar(value), cv::FILLED);
    });
  }
}

cv::Mat MakeTextureLevel0(int kind, Rng* rng) {
  const int n = kTextureSize;
  cv::Mat img(n, n, CV_32FC1, cv::Scalar(128));
  switch (kind) {
    case kMixed:
      AddValueNoise(&img, 256, 40, rng);
      RandomRectangles(&img, 260, 6, 90, 100, rng);
      CheckerPatches(&img, 25, rng);
      Blobs(&img, 220, 3, 28, 100, rng);
      FlatPatches(&img, 6, rng);
      AddValueNoise(&img, 32, 12, rng);
      AddValueNoise(&img, 4, 6, rng);
      break;
    case kPoster:
      AddValueNoise(&img, 128, 30, rng);
      RandomRectangles(&img, 500, 8, 70, 115, rng);
      CheckerPatches(&img, 40, rng);
      Blobs(&img, 300, 4, 22, 110, rng);
      AddValueNoise(&img, 8, 6, rng);
      break;
    case kFloor: {
      img.setTo(cv::Scalar(110));
      AddValueNoise(&img, 128, 25, rng);
      // 0.32 m tiles of slightly different shades, with dark grout.
      const int tile = 32;
      for (int y = 0; y < n; y += tile) {
        for (int x = 0; x < n; x += tile) {
          cv::Mat cell = img(cv::Rect(x, y, tile, tile));
          cell += cv::Scalar(rng->Uniform(-25, 25));
          cv::rectangle(img, cv::Rect(x, y, tile, tile), cv::Scalar(45), 1);
        }
      }
      Blobs(&img, 400, 1, 4, 90, rng);
      AddValueNoise(&img, 4, 8, rng);
      break;
    }
    case kCeiling:
      img.setTo(cv::Scalar(170));
      AddValueNoise(&img, 128, 15, rng);
      RandomRectangles(&img, 12, 40, 90, 80, rng);
      AddValueNoise(&img, 8, 4, rng);
      break;
    case kRepetitive: {
      const int motif = 128;
      cv::Mat m(motif, motif, CV_32FC1, cv::Scalar(140));
      AddValueNoise(&m, 32, 20, rng);
      RandomRectangles(&m, 14, 6, 40, 100, rng);
      Blobs(&m, 10, 3, 12, 100, rng);
      cv::rectangle(m, cv::Rect(0, 0, motif, motif), cv::Scalar(60), 2);
      for (int y = 0; y < n; y += motif) {
        for (int x = 0; x < n; x += motif) m.copyTo(img(cv::Rect(x, y, motif, motif)));
      }
      AddValueNoise(&img, 4, 3, rng);
      break;
    }
    case kPlain:
    default:
      img.setTo(cv::Scalar(150));
      AddValueNoise(&img, 256, 6, rng);
      AddValueNoise(&img, 4, 1.5, rng);
      break;
  }
  cv::Mat out;
  img.convertTo(out, CV_8UC1);  // rounds and saturates
  return out;
}

// `contrast` < 1 scales the texture's deviation from mid-gray (the low-contrast world); 1 leaves
// the texture exactly as before the option existed.
MipTexture MakeTexture(int kind, double contrast, Rng* rng) {
  MipTexture tex;
  tex.levels.push_back(MakeTextureLevel0(kind, rng));
  if (contrast != 1.0) {
    cv::Mat scaled;
    tex.levels.back().convertTo(scaled, CV_8UC1, contrast, 128.0 * (1.0 - contrast));
    tex.levels.back() = scaled;
  }
  // 2x2 box mip chain (tiling is preserved because the side is a power of two).
  while (tex.levels.back().cols > 1) {
    const cv::Mat& src = tex.levels.back();
    const int n = src.cols / 2;
    cv::Mat dst(n, n, CV_8UC1);
    for (int y = 0; y < n; ++y) {
      const uchar* a = src.ptr<uchar>(2 * y);
      const uchar* b = src.ptr<uchar>(2 * y + 1);
      uchar* d = dst.ptr<uchar>(y);
      for (int x = 0; x < n; ++x) {
        d[x] = static_cast<uchar>((a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1] + 2) >> 2);
      }
    }
    tex.levels.push_back(dst);
  }
  return tex;
}

// ------------------------------------------------------------------------------------------
// World building.

class WorldBuilder {
 public:
  WorldBuilder(SyntheticWorld* world, Rng* rng) : world_(world), rng_(rng) {}

  void Quad(int axis, double position, double u_min, double u_max, double v_min, double v_max,
            int texture, float gain) {
    WorldQuad q;
    q.axis = axis;
    q.position = position;
    q.u_min = u_min;
    q.u_max = u_max;
    q.v_min = v_min;
    q.v_max = v_max;
    q.texture = texture;
    q.texture_offset_u = rng_->UniformInt(kTextureSize);
    q.texture_offset_v = rng_->UniformInt(kTextureSize);
    q.gain = gain;
    world_->quads.push_back(q);
  }

  // Axis-aligned rectangle in world coordinates given by its extent on the two in-plane axes.
  // For axis 0 (x = const) u is y and v is z; axis 1: u = z, v = x; axis 2: u = x, v = y.
  void WallX(double x, double y0, double y1, double z0, double z1, int tex, float gain) {
    Quad(0, x, y0, y1, z0, z1, tex, gain);
  }
  void WallY(double y, double x0, double x1, double z0, double z1, int tex, float gain) {
    Quad(1, y, z0, z1, x0, x1, tex, gain);
  }
  void Horizontal(double z, double x0, double x1, double y0, double y1, int tex, float gain) {
    Quad(2, z, x0, x1, y0, y1, tex, gain);
  }

  void Room(double x0, double x1, double y0, double y1, double height, int wall_tex) {
    Horizontal(0.0, x0, x1, y0, y1, kFloor, 1.0f);
    Horizontal(height, x0, x1, y0, y1, kCeiling, 0.95f);
    WallX(x0, y0, y1, 0, height, wall_tex, 0.9f);
    WallX(x1, y0, y1, 0, height, wall_tex, 1.0f);
    WallY(y0, x0, x1, 0, height, wall_tex, 0.85f);
    WallY(y1, x0, x1, 0, height, wall_tex, 0.95f);
  }

  // A box standing on the floor; the bottom face is never visible and is left out.
  void Box(double x0, double x1, double y0, double y1, double height, int tex) {
    const float g = static_cast<float>(rng_->Uniform(0.75, 1.15));
    WallX(x0, y0, y1, 0, height, tex, g * 0.9f);
    WallX(x1, y0, y1, 0, height, tex, g);
    WallY(y0, x0, x1, 0, height, tex, g * 0.8f);
    WallY(y1, x0, x1, 0, height, tex, g * 0.95f);
    Horizontal(height, x0, x1, y0, y1, tex, g * 1.1f);
  }

  // A random box with its footprint centred in [cx +- jitter, cy +- jitter].
  void RandomBox(double cx, double cy, double jitter, double min_size, double max_size) {
    const double sx = rng_->Uniform(min_size, max_size), sy = rng_->Uniform(min_size, max_size);
    const double x = cx + rng_->Uniform(-jitter, jitter), y = cy + rng_->Uniform(-jitter, jitter);
    const double h = rng_->Uniform(0.4, 1.6);
    Box(x - 0.5 * sx, x + 0.5 * sx, y - 0.5 * sy, y + 0.5 * sy, h,
        rng_->Uniform() < 0.6 ? kMixed : kPoster);
  }

 private:
  SyntheticWorld* world_;
  Rng* rng_;
};

double RoundUpToStep(double duration_s) {
  return std::max(1.0, std::ceil(duration_s / kStepS - 1e-9)) * kStepS;
}

MotionSegment Straight(double length_m, double speed) {
  MotionSegment s;
  s.duration_s = RoundUpToStep(length_m / speed);
  s.v_m_per_s = length_m / s.duration_s;
  return s;
}

MotionSegment Arc(double angle_rad, double radius_m, double speed) {
  MotionSegment s;
  const double length = std::abs(angle_rad) * radius_m;
  s.duration_s = RoundUpToStep(length / speed);
  s.v_m_per_s = length / s.duration_s;
  s.omega_rad_per_s = angle_rad / s.duration_s;
  return s;
}

MotionSegment Stop(double duration_s) {
  MotionSegment s;
  s.duration_s = duration_s;
  return s;
}

double PlanDuration(const ScenarioPlan& plan) {
  double total = 0.0;
  for (const MotionSegment& s : plan.segments) total += s.duration_s;
  return total;
}

int64_t SecondsToNs(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

// The encoder script of one straight step whose dead reckoning must move by (forward_m, left_m)
// in the odometry's world frame while its heading goes from `heading_rad` by `dtheta_rad`
// linearly plus a half sine of amplitude wiggle_rad: the counted travel and that amplitude.
struct OdometryStep {
  double travel_m = 0.0;
  double wiggle_rad = 0.0;
};

OdometryStep SolveOdometryStep(double heading_rad, double dtheta_rad, double forward_m,
                               double left_m) {
  // Mean direction cosines of the counted path over the step for a given amplitude (midpoint
  // rule; the heading is smooth).
  constexpr int kSamples = 4000;
  const auto means = [&](double wiggle, double* c, double* s) {
    *c = *s = 0.0;
    for (int k = 0; k < kSamples; ++k) {
      const double u = (k + 0.5) / kSamples;
      const double phi = heading_rad + dtheta_rad * u + wiggle * std::sin(M_PI * u);
      *c += std::cos(phi) / kSamples;
      *s += std::sin(phi) / kSamples;
    }
  };
  // The direction of the step grows with the amplitude: bisection on it.
  const double target = std::atan2(left_m, forward_m);
  double lo = -1.0, hi = 1.0, c = 0, s = 0;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    means(mid, &c, &s);
    (std::atan2(s, c) < target ? lo : hi) = mid;
  }
  OdometryStep step;
  step.wiggle_rad = 0.5 * (lo + hi);
  means(step.wiggle_rad, &c, &s);
  step.travel_m = std::hypot(forward_m, left_m) / std::hypot(c, s);
  return step;
}

void RegularFrames(const SyntheticOptions& o, ScenarioPlan* plan) {
  const int count = o.frames > 0
                        ? o.frames
                        : static_cast<int>(std::floor(PlanDuration(*plan) * o.fps + 1e-6)) + 1;
  for (int k = 0; k < count; ++k) plan->frame_t_ns.push_back(SecondsToNs(k / o.fps));
}

// Body-frame displacement after `tau` seconds of the constant twist (v, u, omega): the exact
// SE(2) exponential, so that the ground truth is exact for arcs and skids alike.
void SegmentDisplacement(const MotionSegment& s, double tau, double* dx, double* dy,
                         double* dtheta) {
  const double v = s.v_m_per_s, u = s.lateral_m_per_s, w = s.omega_rad_per_s;
  const double th = w * tau;
  *dtheta = th;
  if (std::abs(th) < 1e-12) {
    *dx = v * tau;
    *dy = u * tau;
    return;
  }
  *dx = (v * std::sin(th) - u * (1.0 - std::cos(th))) / w;
  *dy = (v * (1.0 - std::cos(th)) + u * std::sin(th)) / w;
}

}  // namespace

ScenarioPlan BuildScenario(const SyntheticOptions& o) {
  ValidateSyntheticOptions(o);
  ScenarioPlan plan;
  plan.world.texel_m = o.texel_m;
  plan.terrain_amplitude_m = o.terrain_amplitude_m;
  plan.terrain_wavelength_m = o.terrain_wavelength_m;
  // Textures come from the seed: each seed of a scenario is a different-looking world.
  Rng rng(o.seed * 0x9E3779B97F4A7C15ULL + 0x51ED);
  for (int kind = 0; kind < kNumTextureKinds; ++kind) {
    plan.world.textures.push_back(MakeTexture(kind, o.texture_contrast, &rng));
  }
  WorldBuilder b(&plan.world, &rng);
  const double v = o.speed_m_per_s;

  if (o.scenario == "straight") {
    // A 12 m x 5 m hall; the robot drives 4 m along +x in the middle, boxes along both sides.
    b.Room(-2.0, 10.0, -2.5, 2.5, 3.0, kMixed);
    for (int i = 0; i < 6; ++i) {
      b.RandomBox(0.8 + 1.5 * i, 1.7, 0.3, 0.4, 0.9);
      b.RandomBox(1.5 + 1.5 * i, -1.7, 0.3, 0.4, 0.9);
    }
    b.RandomBox(8.5, 0.0, 0.5, 0.5, 1.0);
    plan.segments.push_back(Straight(4.0, v));
    plan.description =
        "straight run of 4 m along a hall with boxes on both sides; encoders with the feature-map "
        "paper's faults (Table 1, Encoder): both wheels over-count by 14-36 % (seeds 1-5: the "
        "paper's experiments' Max, 903/617/652/1434/548 mm over the run), a 0.03 % differential "
        "turns the track about 6 mm right, no slip events";
    RegularFrames(o, &plan);
  } else if (o.scenario == "lab-wall") {
    // The thesis's experiment: the robot starts 721.5 cm from a textured lab wall, 257.5 cm from
    // its left edge, with a side wall to the right, and moves toward it about 100 cm per step,
    // stopping for each snapshot. True steps are its Table 1 (dz forward, dx to the right); the
    // encoders count its Table 2: dead reckoning from the ticks reads, at locations 1-4,
    // x = 7/18/34/59 cm to the right, z = 98.4/196.7/294.9/398.3 cm forward and a heading of
    // -0.53/-0.84/-1.20/-1.52 deg (359.47/359.16/358.80/358.48), against the true x = 0/6.5/12/18
    // cm: an input condition, the odometry's error as the thesis's robot had it. Past the fourth
    // step the fourth is repeated.
    const double wall_x = 7.215;
    b.Room(-2.0, wall_x, -3.4, 2.575, 3.0, kMixed);
    // The front wall itself (drawn slightly in front of the room's wall) carries posters.
    b.WallX(wall_x - 0.002, -3.4, 2.575, 0.0, 3.0, kPoster, 1.0f);
    b.Box(4.5, 5.5, 1.8, 2.5, 0.75, kMixed);    // a desk on the left
    b.Box(1.0, 2.2, -3.3, -2.6, 1.2, kPoster);  // a cabinet on the right
    const double true_forward[4] = {1.00, 0.99, 0.99, 1.02};
    const double true_right[4] = {0.0, 0.065, 0.055, 0.060};
    // Table 2's odometry steps: dz forward, dx to the right (cm), heading change (deg).
    const double odo_dz[4] = {0.984, 0.983, 0.982, 1.034};
    const double odo_dx[4] = {0.07, 0.11, 0.16, 0.25};
    const double odo_dtheta_deg[4] = {-0.53, -0.31, -0.36, -0.32};
    double odo_heading = 0.0;  // of the dead reckoning at the start of the step, rad
    const int locations = o.frames > 0 ? o.frames : 5;
    if (locations > 6) {
      throw Error(ErrorCode::kConfig, "frames = " + std::to_string(o.frames) +
                                          ": lab-wall has room for at most 6 locations before "
                                          "the wall");
    }
    const double stop_s = 1.0;
    plan.segments.push_back(Stop(stop_s));
    plan.frame_t_ns.push_back(SecondsToNs(0.5 * stop_s));
    double t = stop_s;
    for (int k = 1; k < locations; ++k) {
      const int i = (k - 1) % 4;
      MotionSegment s = Straight(true_forward[i], v);
      s.lateral_m_per_s = -true_right[i] / s.duration_s;  // to the right = robot -y
      s.encoder_extra_dtheta_rad = odo_dtheta_deg[i] * M_PI / 180.0;
      // The counted travel and the half-sine heading error that make the dead-reckoned step
      // (odometry world frame: x forward, y left) come out as Table 2's.
      const OdometryStep step =
          SolveOdometryStep(odo_heading, s.encoder_extra_dtheta_rad, odo_dz[i], -odo_dx[i]);
      s.encoder_scale = step.travel_m / true_forward[i];
      s.encoder_wiggle_rad = step.wiggle_rad;
      odo_heading += s.encoder_extra_dtheta_rad;
      plan.segments.push_back(s);
      plan.segments.push_back(Stop(stop_s));
      t += s.duration_s + stop_s;
      plan.frame_t_ns.push_back(SecondsToNs(t - 0.5 * stop_s));
    }
    plan.description =
        "thesis lab-wall experiment: stationary snapshots about 100 cm apart toward a textured "
        "wall from 7.2 m; a fixed stereo rig replaces the thesis's active head (pan, tilt and "
        "vergence at zero, parallel horizontal optical axes) with its optics and mounting "
        "(384x288 px, f = 990.4 px, 21.9 deg field of view, baseline 25.2 cm, 79 cm above the "
        "floor); the encoders are scripted so that dead reckoning reads the thesis's Table 2 "
        "odometry (x = 7/18/34/59 cm, z = 98.4/196.7/294.9/398.3 cm, heading -0.53/-0.84/-1.20/"
        "-1.52 deg at locations 1-4) while the robot moves as its Table 1 (x = 0/6.5/12/18 cm): "
        "the odometry's x error of 7/11.5/22/41 cm is an input condition";
  } else if (o.scenario == "loop") {
    // A 10 m x 8 m room with an island of boxes; the robot drives a 6 m x 4 m rounded rectangle
    // counter-clockwise and comes back to its start.
    b.Room(-5.0, 5.0, -4.0, 4.0, 3.0, kMixed);
    for (int i = 0; i < 3; ++i) b.RandomBox(-1.0 + 1.0 * i, 0.0, 0.2, 0.5, 0.8);
    for (int i = 0; i < 5; ++i) {
      b.RandomBox(-4.0 + 2.0 * i, 3.4, 0.2, 0.4, 0.7);
      b.RandomBox(-3.0 + 2.0 * i, -3.4, 0.2, 0.4, 0.7);
    }
    b.RandomBox(4.4, 0.0, 0.3, 0.4, 0.7);
    b.RandomBox(-4.4, 0.5, 0.3, 0.4, 0.7);
    plan.start_x_m = -2.5;
    plan.start_y_m = -2.0;
    const double r = 0.5;
    for (int side = 0; side < 4; ++side) {
      plan.segments.push_back(Straight(side % 2 == 0 ? 5.0 : 3.0, v));
      plan.segments.push_back(Arc(M_PI / 2, r, v));
    }
    plan.description = "closed loop (6 m x 4 m rounded rectangle) around an island of boxes";
    RegularFrames(o, &plan);
  } else if (o.scenario == "corridor") {
    // A 34 m corridor, 2.4 m wide: walls of one repeated motif with pilasters every 4 m, and a
    // plain, low-texture stretch from x = 12 m to 18 m. The robot drives 24 m.
    const double y0 = -1.2, y1 = 1.2, h = 2.6;
    b.Horizontal(0.0, -2.0, 32.0, y0, y1, kFloor, 1.0f);
    b.Horizontal(h, -2.0, 32.0, y0, y1, kCeiling, 0.95f);
    b.WallX(-2.0, y0, y1, 0, h, kMixed, 0.9f);
    b.WallX(32.0, y0, y1, 0, h, kPoster, 1.0f);
    for (double x = -2.0; x < 32.0; x += 2.0) {
      const bool plain = x >= 12.0 && x < 18.0;
      b.WallY(y0, x, x + 2.0, 0, h, plain ? kPlain : kRepetitive, 0.85f);
      b.WallY(y1, x, x + 2.0, 0, h, plain ? kPlain : kRepetitive, 0.95f);
    }
    for (double x = 2.0; x < 30.0; x += 4.0) {
      if (x >= 12.0 && x < 18.0) continue;
      b.Box(x, x + 0.3, y0, y0 + 0.12, h, kRepetitive);
      b.Box(x, x + 0.3, y1 - 0.12, y1, h, kRepetitive);
    }
    plan.segments.push_back(Straight(24.0, v));
    plan.description =
        "24 m along a corridor with a repetitive wall texture and a low-texture stretch at "
        "12-18 m";
    RegularFrames(o, &plan);
  } else if (o.scenario == "road-bend" || o.scenario == "rough-road") {
    // A street at road speed: 30 m along +x, a 90-degree left bend of radius R (road-bend 20 m,
    // rough-road 23 m), 30 m along +y (start (0, 0), bend from (30, 0) to (30 + R, R), end
    // (30 + R, 30 + R)). The road is 12 m wide; blocks of buildings (boxes 3-8 m wide, 3-12 m
    // high) stand 8-24 m from its centre line on both sides, with gaps, over a textured ground.
    const bool rough = o.scenario == "rough-road";
    const double radius = rough ? 23.0 : 20.0;
    b.Horizontal(0.0, -20.0, 85.0, -35.0, 85.0, kFloor, 1.0f);
    auto road_distance = [radius](double x, double y) {
      const double d1 = std::hypot(x - std::clamp(x, 0.0, 30.0), y);
      const double d3 = std::hypot(x - (30.0 + radius), y - std::clamp(y, radius, 30.0 + radius));
      const double a = std::atan2(y - radius, x - 30.0);  // the bend: -90 to 0 degrees
      const double d2 = (a >= -M_PI / 2 && a <= 0.0)
                            ? std::abs(std::hypot(x - 30.0, y - radius) - radius)
                            : std::numeric_limits<double>::infinity();
      return std::min({d1, d2, d3});
    };
    for (double x = -16.0; x <= 80.0; x += 8.0) {
      for (double y = -30.0; y <= 80.0; y += 8.0) {
        const double d = road_distance(x, y);
        if (d < 10.0 || d > 24.0) continue;
        const double sx = rng.Uniform(3.0, 7.0), sy = rng.Uniform(3.0, 7.0);
        const double cx = x + rng.Uniform(-0.5, 0.5), cy = y + rng.Uniform(-0.5, 0.5);
        b.Box(cx - 0.5 * sx, cx + 0.5 * sx, cy - 0.5 * sy, cy + 0.5 * sy, rng.Uniform(3.0, 12.0),
              rng.Uniform() < 0.6 ? kMixed : kPoster);
      }
    }
    plan.segments.push_back(Straight(30.0, v));
    plan.segments.push_back(Arc(M_PI / 2, radius, v));
    plan.segments.push_back(Straight(30.0, v));
    plan.description =
        rough ? "road over uneven ground with KITTI-like optics: 30 m straight, a 90-degree "
                "left bend of radius 23 m, 30 m straight, between blocks of buildings, over "
                "bumps (two oblique sine waves) that the robot's height and attitude follow"
              : "road at 10 m/s with KITTI-like optics: 30 m straight, a 90-degree left bend of "
                "radius 20 m, 30 m straight, between blocks of buildings";
    RegularFrames(o, &plan);
  }
  return plan;
}

namespace {

// The horizontal pose (x, y, heading) of the plan at t seconds.
void PlanarPoseAt(const ScenarioPlan& plan, double t_s, double* x_out, double* y_out,
                  double* theta_out) {
  double x = plan.start_x_m, y = plan.start_y_m, theta = plan.start_theta_rad;
  double remaining = std::max(t_s, 0.0);
  for (const MotionSegment& s : plan.segments) {
    if (remaining <= 0.0) break;
    const double tau = std::min(remaining, s.duration_s);
    double dx, dy, dth;
    SegmentDisplacement(s, tau, &dx, &dy, &dth);
    x += std::cos(theta) * dx - std::sin(theta) * dy;
    y += std::sin(theta) * dx + std::cos(theta) * dy;
    theta += dth;
    remaining -= tau;
  }
  *x_out = x;
  *y_out = y;
  *theta_out = theta;
}

// The two waves of the ground: directions (deg from +x), amplitude and wavelength factors, phase.
struct TerrainWave {
  double direction_deg, amplitude, wavelength, phase;
};
// Phases of pi/2: the ground is level at the origin (a crest of both), so the first pose, to which
// the trajectories are written relative, is level too.
constexpr TerrainWave kTerrainWaves[2] = {{30.0, 1.0, 1.0, M_PI / 2}, {125.0, 0.6, 0.7, M_PI / 2}};

}  // namespace

double TerrainHeight(const ScenarioPlan& plan, double x, double y, Eigen::Vector2d* gradient) {
  if (gradient != nullptr) gradient->setZero();
  if (plan.terrain_amplitude_m == 0.0) return 0.0;
  double h = 0.0;
  for (const TerrainWave& w : kTerrainWaves) {
    const double a = w.direction_deg * M_PI / 180.0;
    const double k = 2.0 * M_PI / (w.wavelength * plan.terrain_wavelength_m);
    const double amplitude = w.amplitude * plan.terrain_amplitude_m;
    const double arg = k * (x * std::cos(a) + y * std::sin(a)) + w.phase;
    h += amplitude * std::sin(arg);
    if (gradient != nullptr) {
      *gradient += amplitude * k * std::cos(arg) * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
  }
  return h;
}

Eigen::Isometry3d CameraShake(const SyntheticOptions& options, int64_t t_ns) {
  Eigen::Isometry3d shake = Eigen::Isometry3d::Identity();
  if (options.shake_deg == 0.0) return shake;
  const double t = t_ns * 1e-9, a = options.shake_deg * M_PI / 180.0;
  shake.linear() =
      (Eigen::AngleAxisd(a * std::sin(2.0 * M_PI * 2.3 * t), Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(a * std::sin(2.0 * M_PI * 3.7 * t + 1.0), Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  return shake;
}

Eigen::Isometry3d PlanPoseAt(const ScenarioPlan& plan, int64_t t_ns) {
  double x, y, theta;
  PlanarPoseAt(plan, std::max<int64_t>(t_ns, 0) * 1e-9, &x, &y, &theta);
  if (plan.terrain_amplitude_m != 0.0) {
    Eigen::Vector2d g;
    const double z = TerrainHeight(plan, x, y, &g);
    // z axis: the ground's normal; x axis: the heading's direction in the tangent plane.
    const Eigen::Vector3d n = Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
    const Eigen::Vector3d f = Eigen::Vector3d(std::cos(theta), std::sin(theta),
                                              g.x() * std::cos(theta) + g.y() * std::sin(theta))
                                  .normalized();
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear().col(0) = f;
    pose.linear().col(1) = n.cross(f);
    pose.linear().col(2) = n;
    pose.translation() = Eigen::Vector3d(x, y, z);
    return pose;
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(x, y, 0.0);
  return pose;
}

std::vector<WheelOdometrySample> SimulateEncoders(const ScenarioPlan& plan,
                                                  const SyntheticOptions& o, int64_t until_t_ns) {
  Rng rng(o.seed * 0xD1B54A32D192ED03ULL + 0xE7C0);
  const double ticks_per_m = o.ticks_per_rev / (2.0 * M_PI * o.wheel_radius_m);
  const double half_base = 0.5 * o.wheel_base_m;
  const double dt_ns = 1e9 / o.odometry_hz;

  // Segment start times, for the travel of each wheel over a sample interval.
  std::vector<double> starts;
  double total = 0.0;
  for (const MotionSegment& s : plan.segments) {
    starts.push_back(total);
    total += s.duration_s;
  }
  // True wheel travel (m) of both wheels over [a, b] seconds, including the segments' scripted
  // encoder errors (they belong to what the encoders count, not to the ground truth).
  auto travel = [&](double a, double b, double* left, double* right) {
    *left = *right = 0.0;
    for (size_t i = 0; i < plan.segments.size(); ++i) {
      const MotionSegment& s = plan.segments[i];
      const double lo = std::max(a, starts[i]), hi = std::min(b, starts[i] + s.duration_s);
      if (hi <= lo) continue;
      const double dt = hi - lo;
      const double l = (s.v_m_per_s - s.omega_rad_per_s * half_base) * dt * s.encoder_scale;
      const double r = (s.v_m_per_s + s.omega_rad_per_s * half_base) * dt * s.encoder_scale;
      // The encoders' scripted heading error at segment time tau: linear plus a half sine.
      const auto heading_error = [&s](double tau) {
        const double u = tau / s.duration_s;
        return s.encoder_extra_dtheta_rad * u + s.encoder_wiggle_rad * std::sin(M_PI * u);
      };
      const double extra =
          half_base * (heading_error(hi - starts[i]) - heading_error(lo - starts[i]));
      *left += l - extra;
      *right += r + extra;
    }
  };

  std::vector<WheelOdometrySample> samples;
  double acc_left = 0.0, acc_right = 0.0;  // continuous counts; the encoders report them rounded
  samples.push_back({0, 0, 0});
  for (int64_t k = 1;; ++k) {
    const int64_t t_ns = static_cast<int64_t>(std::llround(k * dt_ns));
    if (t_ns > until_t_ns) break;
    const int64_t prev_ns = samples.back().t_ns;
    const double a = prev_ns * 1e-9, b = t_ns * 1e-9, dt = b - a;
    double left_m, right_m;
    travel(a, b, &left_m, &right_m);
    if (plan.terrain_amplitude_m != 0.0) {
      // Along the slope: the horizontal travel times the mean of sqrt(1 + slope^2) over the
      // interval (midpoint rule), the slope along the heading under the robot's origin.
      constexpr int kSubsteps = 8;
      double factor = 0.0;
      for (int j = 0; j < kSubsteps; ++j) {
        double x, y, theta;
        PlanarPoseAt(plan, a + (j + 0.5) * dt / kSubsteps, &x, &y, &theta);
        Eigen::Vector2d g;
        TerrainHeight(plan, x, y, &g);
        const double slope = g.x() * std::cos(theta) + g.y() * std::sin(theta);
        factor += std::sqrt(1.0 + slope * slope) / kSubsteps;
      }
      left_m *= factor;
      right_m *= factor;
    }
    double dl = left_m * (1.0 + o.scale_error) * (1.0 + o.slip_left) * ticks_per_m;
    double dr = right_m * (1.0 + o.scale_error) * (1.0 + o.slip_right) * ticks_per_m;
    const bool left_turns = std::abs(left_m) > 1e-12, right_turns = std::abs(right_m) > 1e-12;
    // Random draws happen on every sample, turning or not, so that one parameter change does not
    // shift the whole random stream.
    const double nl = rng.Normal(), nr = rng.Normal();
    const double event_draw = rng.Uniform(), event_wheel = rng.Uniform(),
                 event_size = rng.Uniform();
    if (left_turns) dl += o.bias_left_ticks_per_s * dt + o.tick_noise_sigma * nl;
    if (right_turns) dr += o.bias_right_ticks_per_s * dt + o.tick_noise_sigma * nr;
    if ((left_turns || right_turns) && event_draw < o.slip_event_rate_hz * dt) {
      // A sudden slip: one wheel spins by an extra few centimetres in its direction of travel.
      const double extra = o.slip_event_m * (0.5 + event_size) * ticks_per_m;
      if (event_wheel < 0.5) {
        dl += left_m >= 0 ? extra : -extra;
      } else {
        dr += right_m >= 0 ? extra : -extra;
      }
    }
    acc_left += dl;
    acc_right += dr;
    samples.push_back({t_ns, static_cast<int64_t>(std::llround(acc_left)),
                       static_cast<int64_t>(std::llround(acc_right))});
  }
  return samples;
}

}  // namespace datasets
}  // namespace stereobench
