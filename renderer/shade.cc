// Shading of traced packets: Lambert plus ambient, texture, vertex colour or
// base colour, optional shadow packets; misses see the background.
#include "renderer/shade.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace occ {
namespace render {

LightTerms::LightTerms(const Light& l)
    : color(l.color), ambient(l.ambient), shadows(l.cast_shadows) {
  const Eigen::Vector3f dir = l.direction_w.cast<float>();
  const float n = dir.norm();
  to_light = n > 0 ? Eigen::Vector3f(-dir / n) : Eigen::Vector3f::Zero();
}

namespace {

// A SplitMix64 stream: the texture's parameters, in a fixed order.
class TextureStream {
 public:
  explicit TextureStream(uint64_t seed) : state_(seed ^ 0x74657874757265ULL) {}
  float Uniform(float lo, float hi) {
    state_ += 0x9e3779b97f4a7c15ULL;
    uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return lo + static_cast<float>((z >> 11) * (1.0 / 9007199254740992.0)) * (hi - lo);
  }
  // A uniformly distributed unit vector.
  Eigen::Vector3f Direction() {
    const float z = Uniform(-1, 1), a = Uniform(0, 6.2831853f);
    const float r = std::sqrt(std::max(0.0f, 1 - z * z));
    return {r * std::cos(a), r * std::sin(a), z};
  }

 private:
  uint64_t state_;
};

inline int FloorInt(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i) ? 1 : 0);
}

}  // namespace

AppearanceTerms::AppearanceTerms(const Appearance& a, const Eigen::Matrix3d& R_m2w,
                                 const Eigen::Vector3d& t)
    : recolour(a.mix > 0),
      textured(a.texture > 0),
      color(a.color),
      mix(a.mix),
      texture(a.texture),
      m_from_w(R_m2w.inverse().cast<float>()),
      t_m2w(t.cast<float>()) {
  TextureStream r(a.texture_seed);
  const float period = std::max(a.texture_period_mm, 1e-3f);
  const float k = 6.2831853f / period;
  // One draw per statement: the order of the stream is fixed.
  stripe_a = r.Direction();
  stripe_a *= k * r.Uniform(0.7f, 1.4f);
  stripe_b = r.Direction();
  stripe_b *= k * r.Uniform(0.7f, 1.4f);
  const float c = 1.0f / (period * r.Uniform(0.5f, 1.2f));
  check_a = r.Direction() * c;
  check_b = r.Direction() * c;
  check_c = r.Direction() * c;
  w_a = r.Uniform(0.0f, 1.0f);
  w_b = r.Uniform(0.0f, 1.0f);
  w_check = r.Uniform(0.0f, 1.0f);
  const float sum = w_a + w_b + w_check;
  if (sum > 0) {
    w_a /= sum;
    w_b /= sum;
    w_check /= sum;
  }
}

Eigen::Vector3f AppearanceTerms::Apply(const Eigen::Vector3f& albedo,
                                       const Eigen::Vector3f& p_w) const {
  Eigen::Vector3f out = albedo;
  if (recolour) out = (1 - mix) * out + mix * color;
  if (textured) {
    const Eigen::Vector3f x = m_from_w * (p_w - t_m2w);
    const float sa = 0.5f + 0.5f * std::sin(stripe_a.dot(x));
    const float sb = 0.5f + 0.5f * std::sin(stripe_b.dot(x));
    const int n = FloorInt(check_a.dot(x)) + FloorInt(check_b.dot(x)) + FloorInt(check_c.dot(x));
    const float checks = (n & 1) != 0 ? 1.0f : 0.0f;
    const float pattern = std::clamp(w_a * sa + w_b * sb + w_check * checks, 0.0f, 1.0f);
    out *= 1 - texture * pattern;
  }
  return out;
}

namespace {

inline Eigen::Vector3f SafeNormalized(const Eigen::Vector3f& v) {
  const float n = v.norm();
  return n > 0 ? Eigen::Vector3f(v / n) : v;
}

// Shading terms of the packet's hits, all in world coordinates.
struct PacketTerms {
  float albedo[3][kPacket];
  float ng[3][kPacket];    // geometric normal towards the camera
  float n_dot_l[kPacket];  // shading normal . to_light, >= 0; -1: background
  // Lanes whose shading normal is interpolated: its value before the
  // normalisation, which FinishSmoothNormals does for all lanes at once
  // (n_dot_l is set there).
  alignas(16) float raw_n[3][kPacket];
  alignas(16) int32_t smooth[kPacket];  // -1: such a lane, else 0
};

// Writes lane k's terms; returns true when they hold for every hit on the
// same triangle of the same instance (a flat, uniformly coloured model: the
// camera sees each triangle from one side).
inline bool ShadeHit(const SceneRef& scene, const LightTerms& light, const RTCRayHit16& rh, int k,
                     PacketTerms* out) {
  const InstanceData& inst = (*scene.instances)[rh.hit.instID[0][k]];
  const ModelData& m = *(*scene.models)[inst.model];
  const unsigned prim = rh.hit.primID[k];
  const Eigen::Vector3f d(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]);
  Eigen::Vector3f ng = inst.normal_m2w * m.face_normals[prim];
  if (ng.dot(d) > 0) ng = -ng;
  for (int i = 0; i < 3; ++i) out->ng[i][k] = ng[i];
  Eigen::Vector3f albedo = m.base_color;
  float n_dot_l = ng.dot(light.to_light);
  if (m.smooth_or_coloured) {
    const Eigen::Vector3i& tri = m.triangles[prim];
    const float b1 = rh.hit.u[k], b2 = rh.hit.v[k], b0 = 1.0f - b1 - b2;
    if (!m.normals.empty()) {
      const Eigen::Vector3f n = inst.normal_m2w * (b0 * m.normals[tri[0]] + b1 * m.normals[tri[1]] +
                                                   b2 * m.normals[tri[2]]);
      for (int i = 0; i < 3; ++i) out->raw_n[i][k] = n[i];
      out->smooth[k] = -1;
    }
    if (m.texture && !m.uvs.empty()) {
      const Eigen::Vector2f uv = b0 * m.uvs[tri[0]] + b1 * m.uvs[tri[1]] + b2 * m.uvs[tri[2]];
      // assimp's v runs up from the image's bottom row.
      albedo =
          m.texture->SampleRepeat(uv.x() * m.texture->width, (1.0f - uv.y()) * m.texture->height);
    } else if (!m.colors.empty()) {
      albedo = b0 * m.colors[tri[0]] + b1 * m.colors[tri[1]] + b2 * m.colors[tri[2]];
    }
  }
  const AppearanceTerms& app = inst.appearance;
  if (app.recolour || app.textured) {
    const float t = rh.ray.tfar[k];
    const Eigen::Vector3f p(rh.ray.org_x[k] + t * d.x(), rh.ray.org_y[k] + t * d.y(),
                            rh.ray.org_z[k] + t * d.z());
    albedo = app.Apply(albedo, p);
  }
  out->n_dot_l[k] = std::max(0.0f, n_dot_l);
  for (int i = 0; i < 3; ++i) out->albedo[i][k] = albedo[i];
  return !m.smooth_or_coloured && !app.textured;
}

// The smooth lanes' shading normals: normalised (a zero vector kept),
// turned towards the camera, and n_dot_l = max(0, n . to_light). The same
// IEEE operations in the same order as the scalar code (Eigen's norm() and
// dot() of a 3-vector sum as x + (y + z): its unrolled reduction splits
// 1 + 2; v / n; std::max(0, x)), four lanes at a time.
void FinishSmoothNormals(const RTCRayHit16& rh, const LightTerms& light, PacketTerms* s) {
#if defined(__SSE2__)
  const __m128 zero = _mm_setzero_ps(), sign = _mm_set1_ps(-0.0f);
  const __m128 lx = _mm_set1_ps(light.to_light.x()), ly = _mm_set1_ps(light.to_light.y()),
               lz = _mm_set1_ps(light.to_light.z());
  for (int g = 0; g < kPacket; g += 4) {
    const __m128 lanes =
        _mm_castsi128_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(&s->smooth[g])));
    if (_mm_movemask_ps(lanes) == 0) continue;
    __m128 x = _mm_load_ps(&s->raw_n[0][g]), y = _mm_load_ps(&s->raw_n[1][g]),
           z = _mm_load_ps(&s->raw_n[2][g]);
    const __m128 sq = _mm_add_ps(_mm_mul_ps(x, x), _mm_add_ps(_mm_mul_ps(y, y), _mm_mul_ps(z, z)));
    const __m128 n = _mm_sqrt_ps(sq);
    const __m128 pos = _mm_cmpgt_ps(n, zero);
    x = _mm_or_ps(_mm_and_ps(pos, _mm_div_ps(x, n)), _mm_andnot_ps(pos, x));
    y = _mm_or_ps(_mm_and_ps(pos, _mm_div_ps(y, n)), _mm_andnot_ps(pos, y));
    z = _mm_or_ps(_mm_and_ps(pos, _mm_div_ps(z, n)), _mm_andnot_ps(pos, z));
    const __m128 dx = _mm_loadu_ps(&rh.ray.dir_x[g]), dy = _mm_loadu_ps(&rh.ray.dir_y[g]),
                 dz = _mm_loadu_ps(&rh.ray.dir_z[g]);
    const __m128 nd =
        _mm_add_ps(_mm_mul_ps(x, dx), _mm_add_ps(_mm_mul_ps(y, dy), _mm_mul_ps(z, dz)));
    const __m128 flip = _mm_and_ps(_mm_cmpgt_ps(nd, zero), sign);
    x = _mm_xor_ps(x, flip);
    y = _mm_xor_ps(y, flip);
    z = _mm_xor_ps(z, flip);
    const __m128 nl =
        _mm_add_ps(_mm_mul_ps(x, lx), _mm_add_ps(_mm_mul_ps(y, ly), _mm_mul_ps(z, lz)));
    const __m128 out = _mm_max_ps(nl, zero);  // (nl > 0) ? nl : 0, as std::max(0, nl)
    const __m128 old = _mm_loadu_ps(&s->n_dot_l[g]);
    _mm_storeu_ps(&s->n_dot_l[g], _mm_or_ps(_mm_and_ps(lanes, out), _mm_andnot_ps(lanes, old)));
  }
#else
  for (int k = 0; k < kPacket; ++k) {
    if (!s->smooth[k]) continue;
    Eigen::Vector3f n =
        SafeNormalized(Eigen::Vector3f(s->raw_n[0][k], s->raw_n[1][k], s->raw_n[2][k]));
    if (n.dot(Eigen::Vector3f(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k])) > 0) n = -n;
    s->n_dot_l[k] = std::max(0.0f, n.dot(light.to_light));
  }
#endif
}

inline void CopyLane(int from, int to, PacketTerms* s) {
  for (int i = 0; i < 3; ++i) {
    s->albedo[i][to] = s->albedo[i][from];
    s->ng[i][to] = s->ng[i][from];
  }
  s->n_dot_l[to] = s->n_dot_l[from];
}

}  // namespace

void ShadePacket(const SceneRef& scene, const LightTerms& light, const BackgroundShader& background,
                 const RTCRayHit16& rh, const int* valid, const float* su, const float* sv,
                 RTCIntersectContext* shadow_ctx, float (*acc)[3]) {
  PacketTerms s;
  alignas(64) int shadow_valid[kPacket];
  RTCRay16 shadow;
  bool any_shadow = false;
  // The last flat triangle shaded, whose terms later lanes may copy.
  unsigned flat_inst = RTC_INVALID_GEOMETRY_ID, flat_prim = 0;
  int flat_lane = 0;
  for (int k = 0; k < kPacket; ++k) {
    shadow_valid[k] = 0;
    // Lanes without a shadow ray hold an empty one: Embree's checks may
    // read every lane (its assertion on tnear failed under valgrind).
    shadow.tnear[k] = 0.0f;
    shadow.tfar[k] = -1.0f;
    s.n_dot_l[k] = -1;  // background or invalid
    s.smooth[k] = 0;
    if (!valid[k]) continue;
    if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
      const Eigen::Vector3f c = background.At(su[k], sv[k]);
      for (int i = 0; i < 3; ++i) acc[k][i] += c[i];
      continue;
    }
    const unsigned inst = rh.hit.instID[0][k], prim = rh.hit.primID[k];
    if (inst == flat_inst && prim == flat_prim) {
      CopyLane(flat_lane, k, &s);
    } else if (ShadeHit(scene, light, rh, k, &s)) {
      flat_inst = inst;
      flat_prim = prim;
      flat_lane = k;
    }
  }
  FinishSmoothNormals(rh, light, &s);
  for (int k = 0; k < kPacket; ++k) {
    if (light.shadows && s.n_dot_l[k] > 0) {
      const float t = rh.ray.tfar[k];
      float p[3] = {rh.ray.org_x[k] + t * rh.ray.dir_x[k], rh.ray.org_y[k] + t * rh.ray.dir_y[k],
                    rh.ray.org_z[k] + t * rh.ray.dir_z[k]};
      // Offset off the surface, scaled to the coordinates' magnitude.
      const float scale = std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
      const float eps = 2e-5f * (scale + t) + 1e-4f;
      shadow.org_x[k] = p[0] + eps * s.ng[0][k];
      shadow.org_y[k] = p[1] + eps * s.ng[1][k];
      shadow.org_z[k] = p[2] + eps * s.ng[2][k];
      shadow.dir_x[k] = light.to_light.x();
      shadow.dir_y[k] = light.to_light.y();
      shadow.dir_z[k] = light.to_light.z();
      shadow.tnear[k] = 0.0f;
      shadow.tfar[k] = std::numeric_limits<float>::infinity();
      shadow.time[k] = 0.0f;
      shadow.mask[k] = ~0u;
      shadow.id[k] = static_cast<unsigned>(k);
      shadow.flags[k] = 0;
      shadow_valid[k] = -1;
      any_shadow = true;
    }
  }
  if (any_shadow) rtcOccluded16(shadow_valid, scene.top, shadow_ctx, &shadow);
  for (int k = 0; k < kPacket; ++k) {
    if (s.n_dot_l[k] < 0) continue;
    float direct = s.n_dot_l[k];
    if (shadow_valid[k] && shadow.tfar[k] < 0) direct = 0;  // blocked
    for (int i = 0; i < 3; ++i) {
      acc[k][i] += s.albedo[i][k] * (light.ambient[i] + light.color[i] * direct);
    }
  }
}

}  // namespace render
}  // namespace occ
