#include "perf/renderer_perf.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "geometry/mvee.h"
#include "perf/timing.h"
#include "renderer/renderer.h"
#include "scenes/bundled_models.h"
#include "scenes/mesh_loader.h"
#include "util/error.h"

namespace occ {
namespace {

constexpr int kWidth = 640, kHeight = 480;

// All parts of a model in one mesh, +z up (assimp's files are y up), scaled
// so that the longest side of its box is size_mm, centred in x, y, base at 0.
TriangleMesh Prepare(const Model& model, bool y_up, double size_mm) {
  TriangleMesh out;
  bool normals = true, uvs = true, colors = true;
  for (const TriangleMesh& p : model.parts) {
    normals = normals && !p.normals.empty();
    uvs = uvs && !p.uvs.empty();
    colors = colors && !p.colors.empty();
  }
  const Eigen::Matrix3d R =
      y_up ? Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix()
           : Eigen::Matrix3d::Identity();
  for (const TriangleMesh& p : model.parts) {
    const int base = static_cast<int>(out.positions.size());
    for (const Eigen::Vector3d& x : p.positions) out.positions.push_back(R * x);
    for (const Eigen::Vector3i& t : p.triangles)
      out.triangles.push_back(t + Eigen::Vector3i::Constant(base));
    for (size_t i = 0; normals && i < p.normals.size(); ++i)
      out.normals.push_back((R.cast<float>() * p.normals[i]));
    if (uvs) out.uvs.insert(out.uvs.end(), p.uvs.begin(), p.uvs.end());
    if (colors) out.colors.insert(out.colors.end(), p.colors.begin(), p.colors.end());
  }
  out.base_color = model.parts[0].base_color;
  if (uvs) out.texture_path = model.parts[0].texture_path;
  Eigen::Vector3d lo = out.positions[0], hi = lo;
  for (const Eigen::Vector3d& x : out.positions) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  const double s = size_mm / (hi - lo).maxCoeff();
  const Eigen::Vector3d shift(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z());
  for (Eigen::Vector3d& x : out.positions) x = s * (x - shift);
  return out;
}

TriangleMesh TablePlane(double half) {
  TriangleMesh m;
  m.positions = {{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.base_color = {0.45f, 0.35f, 0.25f};
  return m;
}

struct DuckScene {
  std::vector<TriangleMesh> meshes;       // meshes[0]: the table
  std::vector<RenderInstance> instances;  // instances[0]: the table
  ViewSpec view;
  size_t triangles = 0;
};

DuckScene BuildDuckScene(const std::string& models_dir) {
  DuckScene s;
  s.meshes.push_back(TablePlane(1500));
  s.meshes.push_back(Prepare(LoadModel(models_dir + "/Collada/duck.dae"), true, 110));
  // The duck preset's distractors and sizes (generator/presets.cc).
  const struct {
    const char* name;
    bool y_up;
  } distractors[] = {{"cup", false}, {"teapot", true}, {"wuson", true}, {"fruit", false}};
  for (const auto& d : distractors)
    s.meshes.push_back(Prepare(LoadBundledModel(d.name, models_dir), d.y_up, 120));
  RenderInstance table;
  table.model = 0;
  s.instances.push_back(table);
  for (size_t m = 1; m < s.meshes.size(); ++m) {
    RenderInstance inst;
    inst.model = static_cast<int>(m);
    inst.label = static_cast<int>(m) - 1;  // the duck is 0
    // Around the duck, within the preset's 180 mm layout radius.
    const double angle = -2.2 + 1.5 * m, radius = m == 1 ? 0 : 130 + 10 * m;
    inst.R_m2w = Eigen::AngleAxisd(0.9 * m, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    inst.t_m2w = Eigen::Vector3d(radius * std::cos(angle), radius * std::sin(angle), 0);
    const Ellipsoid e = ComputeMvee(s.meshes[m].positions).ellipsoid;
    Ellipsoid w = e;
    w.center = inst.R_m2w * e.center + inst.t_m2w;
    w.R = inst.R_m2w * e.R;
    inst.bound = w;
    s.instances.push_back(inst);
  }
  for (const TriangleMesh& m : s.meshes) s.triangles += m.triangles.size();
  // 20 degrees above the table, 580 mm away, 55 degrees of horizontal field
  // of view, as the preset's hemisphere trajectory.
  const Eigen::Vector3d target(0, 0, 40);
  const Eigen::Vector3d eye = target + 580 * Eigen::Vector3d(0.32, -0.88, 0.34).normalized();
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  s.view.camera.R_w2c.row(0) = x;
  s.view.camera.R_w2c.row(1) = z.cross(x);
  s.view.camera.R_w2c.row(2) = z;
  s.view.camera.t_w2c = -s.view.camera.R_w2c * eye;
  const double f = 0.5 * kWidth / std::tan(0.5 * 55 * kPi / 180);
  s.view.camera.K << f, 0, 319.5, 0, f, 239.5, 0, 0, 1;
  s.view.rgb_samples = 2;  // the preset's
  s.view.width = kWidth;
  s.view.height = kHeight;
  s.view.light.direction_w = {-0.3, 0.4, -1};
  s.view.background.kind = Background::Kind::kPattern;
  s.view.background.pattern_seed = 3;
  return s;
}

// The bare loop: nothing but Embree, TBB and the two output arrays.
class BareLoop {
 public:
  explicit BareLoop(const DuckScene& s) : device_(rtcNewDevice(nullptr)) {
    top_ = rtcNewScene(device_);
    for (const TriangleMesh& m : s.meshes) {
      RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.positions.size()));
      for (size_t i = 0; i < m.positions.size(); ++i)
        for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(m.positions[i][k]);
      auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.triangles.size()));
      for (size_t i = 0; i < m.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) t[3 * i + k] = static_cast<unsigned>(m.triangles[i][k]);
      rtcCommitGeometry(g);
      RTCScene ms = rtcNewScene(device_);
      rtcSetSceneBuildQuality(ms, RTC_BUILD_QUALITY_HIGH);
      rtcAttachGeometry(ms, g);
      rtcReleaseGeometry(g);
      rtcCommitScene(ms);
      models_.push_back(ms);
    }
    for (size_t i = 0; i < s.instances.size(); ++i) {
      const RenderInstance& in = s.instances[i];
      RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(g, models_[in.model]);
      float xfm[12];
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) xfm[3 * c + r] = static_cast<float>(in.R_m2w(r, c));
      for (int r = 0; r < 3; ++r) xfm[9 + r] = static_cast<float>(in.t_m2w[r]);
      rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
      rtcCommitGeometry(g);
      rtcAttachGeometryByID(top_, g, static_cast<unsigned>(i));
      rtcReleaseGeometry(g);
      labels_.push_back(in.label);
    }
    rtcCommitScene(top_);
    const Camera& c = s.view.camera;
    const Eigen::Matrix3d M = c.R_w2c.transpose() * c.K.inverse();
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) m_[r][k] = static_cast<float>(M(r, k));
      o_[r] = static_cast<float>(c.Centre()[r]);
    }
    ids.resize(kWidth * kHeight);
    depth.resize(kWidth * kHeight);
  }
  ~BareLoop() {
    rtcReleaseScene(top_);
    for (RTCScene s : models_) rtcReleaseScene(s);
    rtcReleaseDevice(device_);
  }

  void Trace16() {
    Tiles([this](int u0, int v0) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      alignas(64) int valid[16];
      RTCRayHit16 rh;
      for (int v = v0; v < v0 + 16; v += 4) {
        for (int u = u0; u < u0 + 16; u += 4) {
          for (int k = 0; k < 16; ++k) {
            valid[k] = -1;
            const float x = static_cast<float>(u + (k & 3)), y = static_cast<float>(v + (k >> 2));
            rh.ray.org_x[k] = o_[0];
            rh.ray.org_y[k] = o_[1];
            rh.ray.org_z[k] = o_[2];
            rh.ray.dir_x[k] = m_[0][0] * x + m_[0][1] * y + m_[0][2];
            rh.ray.dir_y[k] = m_[1][0] * x + m_[1][1] * y + m_[1][2];
            rh.ray.dir_z[k] = m_[2][0] * x + m_[2][1] * y + m_[2][2];
            rh.ray.tnear[k] = 0;
            rh.ray.tfar[k] = std::numeric_limits<float>::infinity();
            rh.ray.time[k] = 0;
            rh.ray.mask[k] = ~0u;
            rh.ray.flags[k] = 0;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
          }
          rtcIntersect16(valid, top_, &ctx, &rh);
          for (int k = 0; k < 16; ++k) {
            const size_t p = static_cast<size_t>(v + (k >> 2)) * kWidth + u + (k & 3);
            const bool hit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
            ids[p] = hit ? labels_[rh.hit.instID[0][k]] : -1;
            depth[p] = hit ? rh.ray.tfar[k] : 0.0f;
          }
        }
      }
    });
  }

  void Trace1() {
    Tiles([this](int u0, int v0) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      RTCRayHit rh;
      for (int v = v0; v < v0 + 16; ++v) {
        for (int u = u0; u < u0 + 16; ++u) {
          const float x = static_cast<float>(u), y = static_cast<float>(v);
          rh.ray.org_x = o_[0];
          rh.ray.org_y = o_[1];
          rh.ray.org_z = o_[2];
          rh.ray.dir_x = m_[0][0] * x + m_[0][1] * y + m_[0][2];
          rh.ray.dir_y = m_[1][0] * x + m_[1][1] * y + m_[1][2];
          rh.ray.dir_z = m_[2][0] * x + m_[2][1] * y + m_[2][2];
          rh.ray.tnear = 0;
          rh.ray.tfar = std::numeric_limits<float>::infinity();
          rh.ray.time = 0;
          rh.ray.mask = ~0u;
          rh.ray.flags = 0;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(top_, &ctx, &rh);
          const size_t p = static_cast<size_t>(v) * kWidth + u;
          const bool hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
          ids[p] = hit ? labels_[rh.hit.instID[0]] : -1;
          depth[p] = hit ? rh.ray.tfar : 0.0f;
        }
      }
    });
  }

  std::vector<int32_t> ids;
  std::vector<float> depth;

 private:
  // 16 x 16 tiles (640 x 480 divides evenly).
  template <typename Fn>
  static void Tiles(Fn&& tile) {
    tbb::parallel_for(tbb::blocked_range2d<int>(0, kHeight / 16, 0, kWidth / 16),
                      [&](const tbb::blocked_range2d<int>& r) {
                        for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
                          for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx)
                            tile(16 * tx, 16 * ty);
                      });
  }

  RTCDevice device_;
  RTCScene top_ = nullptr;
  std::vector<RTCScene> models_;
  std::vector<int32_t> labels_;
  float m_[3][3], o_[3];
};

template <typename Fn>
double TimeMs(Fn&& fn) {
  const auto t0 = std::chrono::steady_clock::now();
  fn();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int RendererPerfCases(const PerfOptions& options, const PerfFigure& figure) {
  const std::string key = "render_duck";
  if (!options.filter.empty() && key.find(options.filter) == std::string::npos) return 0;
  const DuckScene scene = BuildDuckScene(options.models_dir);
  Renderer renderer;
  const double build_ms = TimeMs([&] {
    for (const TriangleMesh& m : scene.meshes) renderer.AddModel(m);
  });
  std::vector<double> layout_us;
  for (int i = 0; i < 20; ++i)
    layout_us.push_back(1e3 * TimeMs([&] { renderer.SetLayout(scene.instances); }));
  BareLoop bare(scene);

  ViewSpec visible = scene.view, frame = scene.view, shadows = scene.view;
  visible.want_rgb = visible.want_amodal = false;
  ViewSpec rgb_only = scene.view, amodal_only = scene.view, one_sample = scene.view;
  one_sample.rgb_samples = 1;  // no edge antialiasing
  rgb_only.want_amodal = false;
  amodal_only.want_rgb = false;
  shadows.light.cast_shadows = true;
  Frame out, out_v, out_f, out_s, out_r, out_a,
      out_1;  // reused across rounds, as a generator would
  // One warm-up round, then interleaved rounds: the machine's load drifts.
  std::vector<double> t16, t1, tv, tf, ts, tr, ta, t_1;
  for (int round = -1; round < std::max(1, options.repeats); ++round) {
    const double a = TimeMs([&] { bare.Trace16(); });
    const double a1 = TimeMs([&] { bare.Trace1(); });
    const double b = TimeMs([&] { renderer.Render(visible, &out_v); });
    const double c = TimeMs([&] { renderer.Render(frame, &out_f); });
    const double d = TimeMs([&] { renderer.Render(shadows, &out_s); });
    const double e = TimeMs([&] { renderer.Render(rgb_only, &out_r); });
    const double f = TimeMs([&] { renderer.Render(amodal_only, &out_a); });
    const double g = TimeMs([&] { renderer.Render(one_sample, &out_1); });
    if (round < 0) continue;
    t_1.push_back(g);
    tr.push_back(e);
    ta.push_back(f);
    t16.push_back(a);
    t1.push_back(a1);
    tv.push_back(b);
    tf.push_back(c);
    ts.push_back(d);
  }
  const double bare_ms = std::min(Median(t16), Median(t1));
  figure(key + "_threads", tbb::this_task_arena::max_concurrency(), "count");
  figure(key + "_triangles", static_cast<double>(scene.triangles), "count");
  figure(key + "_build_ms", build_ms, "ms");
  figure(key + "_layout_us", Median(layout_us), "us");
  figure(key + "_bare16_ms", Median(t16), "ms");
  figure(key + "_bare1_ms", Median(t1), "ms");
  figure(key + "_visible_ms", Median(tv), "ms");
  figure(key + "_frame_ms", Median(tf), "ms");
  figure(key + "_frame_shadows_ms", Median(ts), "ms");
  figure(key + "_visible_rgb_ms", Median(tr), "ms");
  figure(key + "_visible_amodal_ms", Median(ta), "ms");
  figure(key + "_frame_one_sample_ms", Median(t_1), "ms");
  figure(key + "_visible_vs_bare", Median(tv) / bare_ms, "x");
  figure(key + "_frame_vs_bare", Median(tf) / bare_ms, "x");
  figure(key + "_frame_shadows_vs_bare", Median(ts) / bare_ms, "x");

  // What the frame holds, and agreement of the two visible passes.
  out = renderer.Render(frame);
  int64_t amodal_rays = 0, visible_px = 0, mismatch = 0;
  for (const AmodalMask& m : out.amodal) amodal_rays += int64_t{m.w} * m.h;
  bare.Trace16();
  for (size_t p = 0; p < out.visible_label.size(); ++p) {
    visible_px += out.visible_label[p] >= 0;
    mismatch += out.visible_label[p] != bare.ids[p];
  }
  figure(key + "_labelled_px", static_cast<double>(visible_px), "count");
  figure(key + "_amodal_region_px", static_cast<double>(amodal_rays), "count");
  figure(key + "_id_mismatch_px", static_cast<double>(mismatch), "count");
  for (const std::string& w : renderer.Warnings()) figure(key + "_warning: " + w, 1, "");
  return 1;
}

}  // namespace occ
