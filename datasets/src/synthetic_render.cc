// The ray-casting renderer. Two passes per image:
//  1. visibility: every rectangle is clipped to the near plane and projected; only the pixels of
//     its screen bounding box cast a ray against it (one division each), keeping the nearest hit
//     in a depth buffer -- so each pixel tests the few rectangles that can cover it;
//  2. shading: one trilinear, mip-mapped texture lookup per pixel, the level chosen from the
//     pixel's footprint on the surface, so that distant texture is filtered instead of aliasing
//     and features stay stable from frame to frame.
// Ray directions are set up per row and stepped along it; all buffers persist across frames.
#include "stereobench/datasets/synthetic.h"
#include "stereobench/error.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace stereobench {
namespace datasets {
namespace {

constexpr double kNearM = 0.02;
constexpr int kNoiseTableBits = 16;

// log2 for positive floats, exact at powers of two and linear in between (max error 0.09):
// plenty for choosing a mip level, and cheaper than std::log2.
inline float FastLog2(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof(bits));
  const int exponent = static_cast<int>((bits >> 23) & 0xff) - 127;
  const uint32_t mantissa_bits = (bits & 0x7fffff) | 0x3f800000;
  float mantissa;
  std::memcpy(&mantissa, &mantissa_bits, sizeof(mantissa));
  return static_cast<float>(exponent) + (mantissa - 1.0f);
}

inline float Bilinear(const cv::Mat& level, float u, float v) {
  const int n = level.cols;  // square, power of two
  const int mask = n - 1;
  const float su = u - 0.5f, sv = v - 0.5f;
  const float fu = std::floor(su), fv = std::floor(sv);
  const float wu = su - fu, wv = sv - fv;
  const int x0 = static_cast<int>(fu) & mask, y0 = static_cast<int>(fv) & mask;
  const int x1 = (x0 + 1) & mask, y1 = (y0 + 1) & mask;
  const uchar* r0 = level.ptr<uchar>(y0);
  const uchar* r1 = level.ptr<uchar>(y1);
  const float a = r0[x0] + (r0[x1] - r0[x0]) * wu;
  const float b = r1[x0] + (r1[x1] - r1[x0]) * wu;
  return a + (b - a) * wv;
}

}  // namespace

struct SyntheticRenderer::Impl {
  PinholeStereo camera;
  double noise_sigma = 0.0;
  double blur_sigma_px = 0.0;
  std::vector<float> depth;  // camera z of the nearest hit, +inf when none
  std::vector<int> hit_quad;
  std::vector<float> hit_u, hit_v;  // hit point on the rectangle, m, in its (u, v) axes
  std::vector<float> noise_table;   // standard normals
};

SyntheticRenderer::SyntheticRenderer(const PinholeStereo& camera, const SyntheticOptions& options)
    : impl_(new Impl) {
  impl_->camera = camera;
  impl_->noise_sigma = options.image_noise_sigma;
  impl_->blur_sigma_px = options.blur_sigma_px;
  const size_t n = static_cast<size_t>(camera.width) * camera.height;
  impl_->depth.resize(n);
  impl_->hit_quad.resize(n);
  impl_->hit_u.resize(n);
  impl_->hit_v.resize(n);
  Rng rng(0x6E6F697365ULL);  // fixed: the per-image noise seed picks offsets into this table
  impl_->noise_table.resize(size_t(1) << kNoiseTableBits);
  for (float& v : impl_->noise_table) v = static_cast<float>(rng.Normal());
}

SyntheticRenderer::~SyntheticRenderer() = default;

void SyntheticRenderer::Render(const SyntheticWorld& world, const Eigen::Isometry3d& world_from_cam,
                               double gain, uint64_t noise_seed, cv::Mat* image, cv::Mat* depth) {
  Impl& im = *impl_;
  const PinholeStereo& cam = im.camera;
  const int W = cam.width, H = cam.height;
  std::fill(im.depth.begin(), im.depth.end(), std::numeric_limits<float>::infinity());
  std::fill(im.hit_quad.begin(), im.hit_quad.end(), -1);

  const Eigen::Matrix3d R = world_from_cam.linear();  // columns: camera axes in the world
  const Eigen::Vector3d o = world_from_cam.translation();
  const Eigen::Isometry3d cam_from_world = world_from_cam.inverse();

  // Pass 1: visibility.
  for (size_t qi = 0; qi < world.quads.size(); ++qi) {
    const WorldQuad& q = world.quads[qi];
    const int a = q.axis, ua = (a + 1) % 3, va = (a + 2) % 3;
    // The ray cannot hit the plane from its own position; skip planes through the camera.
    const double plane_offset = q.position - o[a];
    if (std::abs(plane_offset) < 1e-9) continue;

    // Corners in the camera frame, clipped to z >= near (Sutherland-Hodgman, one plane).
    Eigen::Vector3d corners[4];
    const double us[4] = {q.u_min, q.u_max, q.u_max, q.u_min};
    const double vs[4] = {q.v_min, q.v_min, q.v_max, q.v_max};
    for (int i = 0; i < 4; ++i) {
      Eigen::Vector3d p;
      p[a] = q.position;
      p[ua] = us[i];
      p[va] = vs[i];
      corners[i] = cam_from_world * p;
    }
    Eigen::Vector3d clipped[8];
    int nc = 0;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d& p0 = corners[i];
      const Eigen::Vector3d& p1 = corners[(i + 1) % 4];
      const bool in0 = p0.z() >= kNearM, in1 = p1.z() >= kNearM;
      if (in0) clipped[nc++] = p0;
      if (in0 != in1) {
        const double s = (kNearM - p0.z()) / (p1.z() - p0.z());
        clipped[nc++] = p0 + s * (p1 - p0);
      }
    }
    if (nc == 0) continue;
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (int i = 0; i < nc; ++i) {
      const double px = cam.fx * clipped[i].x() / clipped[i].z() + cam.cx;
      const double py = cam.fy * clipped[i].y() / clipped[i].z() + cam.cy;
      xmin = std::min(xmin, px);
      xmax = std::max(xmax, px);
      ymin = std::min(ymin, py);
      ymax = std::max(ymax, py);
    }
    const int x0 = std::max(0, static_cast<int>(std::floor(xmin)));
    const int x1 = std::min(W - 1, static_cast<int>(std::ceil(xmax)));
    const int y0 = std::max(0, static_cast<int>(std::floor(ymin)));
    const int y1 = std::min(H - 1, static_cast<int>(std::ceil(ymax)));
    if (x0 > x1 || y0 > y1) continue;

    // d(x, y) = R * ((x - cx)/fx, (y - cy)/fy, 1): linear in x along a row.
    const double step_a = R(a, 0) / cam.fx, step_u = R(ua, 0) / cam.fx, step_v = R(va, 0) / cam.fx;
    const float umin = static_cast<float>(q.u_min), umax = static_cast<float>(q.u_max);
    const float vmin = static_cast<float>(q.v_min), vmax = static_cast<float>(q.v_max);
    for (int y = y0; y <= y1; ++y) {
      const double yn = (y - cam.cy) / cam.fy;
      const double xn0 = (x0 - cam.cx) / cam.fx;
      double da = R(a, 2) + yn * R(a, 1) + xn0 * R(a, 0);
      double du = R(ua, 2) + yn * R(ua, 1) + xn0 * R(ua, 0);
      double dv = R(va, 2) + yn * R(va, 1) + xn0 * R(va, 0);
      const size_t row = static_cast<size_t>(y) * W;
      for (int x = x0; x <= x1; ++x, da += step_a, du += step_u, dv += step_v) {
        const double t = plane_offset / da;  // camera z of the hit, since d has unit z
        const size_t p = row + x;
        if (!(t > kNearM) || t >= im.depth[p]) continue;
        const float hu = static_cast<float>(o[ua] + t * du);
        if (hu < umin || hu > umax) continue;
        const float hv = static_cast<float>(o[va] + t * dv);
        if (hv < vmin || hv > vmax) continue;
        im.depth[p] = static_cast<float>(t);
        im.hit_quad[p] = static_cast<int>(qi);
        im.hit_u[p] = hu;
        im.hit_v[p] = hv;
      }
    }
  }

  // Pass 2: shading.
  image->create(H, W, CV_8UC1);
  Rng noise_rng(noise_seed);
  const int noise_mask = (1 << kNoiseTableBits) - 1;
  const float sigma = static_cast<float>(im.noise_sigma);
  const float inv_texel = static_cast<float>(1.0 / world.texel_m);
  const float inv_fx_texel = static_cast<float>(1.0 / (cam.fx * world.texel_m));
  for (int y = 0; y < H; ++y) {
    uchar* out = image->ptr<uchar>(y);
    const double yn = (y - cam.cy) / cam.fy;
    int noise_index = static_cast<int>(noise_rng.NextU64() >> 40) & noise_mask;
    const size_t row = static_cast<size_t>(y) * W;
    for (int x = 0; x < W; ++x) {
      const size_t p = row + x;
      const int qi = im.hit_quad[p];
      float value = 0.0f;
      if (qi >= 0) {
        const WorldQuad& q = world.quads[qi];
        const MipTexture& tex = world.textures[q.texture];
        const int a = q.axis;
        const double xn = (x - cam.cx) / cam.fx;
        const float da = static_cast<float>(R(a, 2) + yn * R(a, 1) + xn * R(a, 0));
        const float dnorm = std::sqrt(static_cast<float>(xn * xn + yn * yn + 1.0));
        // Footprint of the pixel on the surface in texels: distance over focal length, stretched
        // by the incidence angle (the larger axis of the footprint, so nothing aliases).
        const float footprint = im.depth[p] * dnorm * inv_fx_texel / std::max(std::abs(da), 1e-3f);
        const float u = (im.hit_u[p] - static_cast<float>(q.u_min)) * inv_texel +
                        static_cast<float>(q.texture_offset_u);
        const float v = (im.hit_v[p] - static_cast<float>(q.v_min)) * inv_texel +
                        static_cast<float>(q.texture_offset_v);
        const int levels = static_cast<int>(tex.levels.size());
        float lod = footprint > 1.0f ? FastLog2(footprint) : 0.0f;
        lod = std::min(lod, static_cast<float>(levels - 1));
        const int l0 = static_cast<int>(lod);
        const float f = lod - l0;
        const float scale0 = 1.0f / static_cast<float>(1 << l0);
        float sample = Bilinear(tex.levels[l0], u * scale0, v * scale0);
        if (f > 0.0f && l0 + 1 < levels) {
          const float s1 = Bilinear(tex.levels[l0 + 1], u * scale0 * 0.5f, v * scale0 * 0.5f);
          sample += (s1 - sample) * f;
        }
        value = sample * q.gain * static_cast<float>(gain);
      }
      if (sigma > 0.0f) {
        value += sigma * im.noise_table[noise_index];
        noise_index = (noise_index + 1) & noise_mask;
      }
      const int v8 = static_cast<int>(value + 0.5f);
      out[x] = static_cast<uchar>(v8 < 0 ? 0 : (v8 > 255 ? 255 : v8));
    }
  }
  if (im.blur_sigma_px > 0.0) {
    cv::GaussianBlur(*image, *image, cv::Size(0, 0), im.blur_sigma_px, im.blur_sigma_px,
                     cv::BORDER_REFLECT_101);
  }
  if (depth != nullptr) {
    depth->create(H, W, CV_32FC1);
    for (int y = 0; y < H; ++y) {
      float* d = depth->ptr<float>(y);
      const float* src = im.depth.data() + static_cast<size_t>(y) * W;
      for (int x = 0; x < W; ++x) d[x] = std::isfinite(src[x]) ? src[x] : 0.0f;
    }
  }
}

}  // namespace datasets
}  // namespace stereobench
