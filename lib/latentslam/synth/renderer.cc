#include "latentslam/synth/renderer.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace lslam::synth {
namespace {

inline uint32_t Hash(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

inline float HashUnit(int a, int b, int c) {  // [0, 1) from three integers
  return float(Hash(uint32_t(a) * 73856093U ^ uint32_t(b) * 19349663U ^ uint32_t(c) * 83492791U) >> 8) *
         (1.0f / 16777216.0f);
}

inline float Fract(float x) { return x - std::floor(x); }

const Eigen::Vector3f kSun = Eigen::Vector3f(0.35f, 0.55f, 1.0f).normalized();

}  // namespace

Renderer::Renderer(const Scene& scene, const CameraOptions& camera)
    : scene_(scene), camera_(camera), bvh_(scene.boxes) {
  const int w = camera_.width, h = camera_.height;
  const float f = float(0.5 * w / std::tan(0.5 * camera_.hfov_deg * M_PI / 180.0));
  const float cx = 0.5f * float(w), cy = 0.5f * float(h);
  ray_a_.resize(size_t(w));
  ray_b_.resize(size_t(h));
  for (int u = 0; u < w; ++u) ray_a_[size_t(u)] = (cx - (float(u) + 0.5f)) / f;
  for (int v = 0; v < h; ++v) ray_b_[size_t(v)] = (cy - (float(v) + 0.5f)) / f;
}

Eigen::Vector3f Renderer::Shade(const Eigen::Vector3f& p, const Eigen::Vector3f& dir, float dist, const RayHit& hit,
                                bool hit_box, int hall_face) const {
  Eigen::Vector3f base;
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  if (hit_box) {
    const Box& b = scene_.boxes[size_t(hit.box)];
    normal[hit.axis] = dir[hit.axis] > 0 ? -1.0f : 1.0f;
    base = Eigen::Vector3f(b.color[0], b.color[1], b.color[2]);
    // Coordinates across the face, relative to the box, for patterns.
    const int ua = hit.axis == 0 ? 1 : 0, va = hit.axis == 2 ? 1 : 2;
    const float us = (p[ua] - b.min[ua]) / std::max(1e-3f, b.max[ua] - b.min[ua]);
    const float vs = (p[va] - b.min[va]) / std::max(1e-3f, b.max[va] - b.min[va]);
    const float edge = std::min(std::min(us, 1 - us), std::min(vs, 1 - vs));
    switch (b.material) {
      case Material::kCardboard:
        if (hit.axis != 2 && std::fabs(vs - 0.5f) < 0.06f) base *= 0.8f;  // tape around the box
        if (hit.axis != 2 && us > 0.2f && us < 0.45f && vs > 0.62f && vs < 0.8f) {
          base = Eigen::Vector3f(235, 235, 228);  // a label
        }
        if (edge < 0.03f) base *= 0.75f;
        break;
      case Material::kEquipment:
        if (hit.axis != 2 && vs > 0.7f && vs < 0.78f && us > 0.1f && us < 0.9f) base *= 1.6f;
        if (hit.axis != 2 && us > 0.82f && us < 0.86f && vs > 0.3f && vs < 0.36f) {
          base = Eigen::Vector3f(60, 220, 80);  // a status LED
        }
        break;
      case Material::kCrate:
        if (hit.axis != 2 && Fract(us * 5.0f) < 0.22f && vs > 0.15f && vs < 0.85f) base *= 0.6f;
        break;
      case Material::kMetal:
        if (edge < 0.08f) base *= 0.85f;
        break;
      case Material::kPlain:
        if (edge < 0.02f) base *= 0.85f;
        break;
    }
  } else if (hall_face == 2 && dir.z() < 0) {  // floor: blue-grey tiles with grout lines
    normal = Eigen::Vector3f(0, 0, 1);
    const float ts = scene_.tile_size;
    const float fx = Fract(p.x() / ts), fy = Fract(p.y() / ts);
    const int tx = int(std::floor(p.x() / ts)), ty = int(std::floor(p.y() / ts));
    const float shade = 0.96f + 0.08f * HashUnit(tx, ty, 7);
    base = Eigen::Vector3f(78, 128, 134) * shade;
    if (fx < 0.025f || fy < 0.025f) base *= 0.72f;
  } else if (hall_face == 2) {  // ceiling with strip lights
    for (const Light& l : scene_.lights) {
      if (p.x() >= l.x0 && p.x() <= l.x1 && p.y() >= l.y0 && p.y() <= l.y1) {
        return Eigen::Vector3f(255, 255, 248);
      }
    }
    normal = Eigen::Vector3f(0, 0, -1);
    base = Eigen::Vector3f(172, 174, 178);
    if (Fract(p.y() / 2.4f) < 0.02f) base *= 0.8f;  // ceiling beams
  } else {                                          // walls: off-white with a skirting board
    normal[hall_face] = dir[hall_face] > 0 ? -1.0f : 1.0f;
    base = Eigen::Vector3f(206, 206, 200);
    if (p.z() < 0.1f) base = Eigen::Vector3f(140, 142, 146);
  }
  // Ambient + Lambert from a high light, plus light reflected up from the floor, then a mild
  // distance falloff that makes depth readable.
  const float lambert = std::max(0.0f, normal.dot(kSun));
  const float bounce = std::max(0.0f, -normal.z()) * 0.25f;
  const float light = 0.5f + 0.5f * lambert + bounce;
  const float falloff = 0.62f + 0.38f * std::exp(-dist / 7.0f);
  return base * (light * falloff);
}

void Renderer::Render(const CameraPose& pose, uint64_t noise_seed, uint8_t* rgb, float* depth) const {
  const int w = camera_.width, h = camera_.height;
  const float cy = std::cos(pose.yaw), sy = std::sin(pose.yaw);
  const float cp = std::cos(pose.pitch), sp = std::sin(pose.pitch);
  const float cr = std::cos(pose.roll), sr = std::sin(pose.roll);
  const Eigen::Vector3f fwd(cp * cy, cp * sy, sp);
  const Eigen::Vector3f left0(-sy, cy, 0);
  const Eigen::Vector3f up0 = fwd.cross(left0);
  const Eigen::Vector3f left = cr * left0 + sr * up0;
  const Eigen::Vector3f up = cr * up0 - sr * left0;
  const Eigen::Vector3f& o = pose.position;
  const Eigen::Vector3f& hall = scene_.hall;
  const float noise = float(camera_.noise_std);
  const uint32_t seed = Hash(uint32_t(noise_seed) ^ Hash(uint32_t(noise_seed >> 32)));

  for (int v = 0; v < h; ++v) {
    const Eigen::Vector3f row = fwd + ray_b_[size_t(v)] * up;
    for (int u = 0; u < w; ++u) {
      Ray ray;
      ray.origin = o;
      ray.dir = row + ray_a_[size_t(u)] * left;
      ray.inv_dir = ray.dir.cwiseInverse();
      // Leaving the hall: the nearest wall, floor or ceiling in the ray's direction.
      float t_hall = std::numeric_limits<float>::infinity();
      int face = 0;
      for (int a = 0; a < 3; ++a) {
        const float bound = ray.dir[a] > 0 ? hall[a] : 0.0f;
        const float t = (bound - o[a]) * ray.inv_dir[a];
        if (t > 0 && t < t_hall) {
          t_hall = t;
          face = a;
        }
      }
      const RayHit hit = bvh_.Intersect(ray, t_hall);
      const bool hit_box = hit.box >= 0;
      const float t = hit_box ? hit.t : t_hall;
      const Eigen::Vector3f p = o + t * ray.dir;
      const float dist = t * ray.dir.norm();
      Eigen::Vector3f c = Shade(p, ray.dir, dist, hit, hit_box, face);
      const size_t i = size_t(v) * size_t(w) + size_t(u);
      if (noise > 0) {
        const uint32_t hsh = Hash(seed ^ uint32_t(i) * 2654435761U);
        // Sum of two uniforms: a cheap, bounded, roughly Gaussian noise with std `noise`.
        const float n = (float(hsh & 0xffff) + float(hsh >> 16)) * (1.0f / 65536.0f) - 1.0f;
        c.array() += n * noise * 2.45f;
      }
      for (int k = 0; k < 3; ++k) {
        rgb[3 * i + size_t(k)] = uint8_t(std::min(255.0f, std::max(0.0f, c[k]) + 0.5f));
      }
      if (depth != nullptr) depth[i] = t;  // dir has unit forward component: t is depth
    }
  }
}

}  // namespace lslam::synth
