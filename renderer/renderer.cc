// Renderer: the Embree device, one BVH per model, the per-layout top-level
// scene, input validation and the order of the passes.
#include "renderer/renderer.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <set>

#include "renderer/internal/render_internal.h"
#include "util/error.h"

namespace occ {

using render::InstanceData;
using render::LinearImage;
using render::ModelData;

struct Renderer::Impl {
  RTCDevice device = nullptr;
  std::vector<std::unique_ptr<ModelData>> models;
  std::vector<InstanceData> instances;
  RTCScene top = nullptr;
  std::map<std::string, std::shared_ptr<const LinearImage>> textures;
  std::vector<std::string> warnings;
  std::string last_error;  // written by Embree's error callback
  // Render is const: its caches and scratch are guarded by one mutex, so
  // calls from several threads are serialised, not corrupted.
  mutable std::mutex render_mutex;
  mutable std::map<std::string, std::shared_ptr<const LinearImage>> backgrounds;
  mutable std::vector<int32_t> instance_scratch;
  // The background of the last RGB view and, from its second view on, its
  // pixel-centre table (BackgroundShader::BuildPixelTable): a static
  // scene's views share one background; views that each draw their own
  // never build one.
  mutable Background last_background;
  mutable int last_width = 0, last_height = 0;
  mutable std::vector<float> background_table;
  mutable bool background_table_valid = false;

  void Check(const char* what) {
    const RTCError code = rtcGetDeviceError(device);
    if (code != RTC_ERROR_NONE) {
      throw Error(Error::Kind::kFailure, "", "renderer",
                  std::string("Embree failed to ") + what + ": " +
                      (last_error.empty() ? "error " + std::to_string(code) : last_error));
    }
  }

  void ReleaseLayout() {
    for (InstanceData& inst : instances)
      if (inst.alone != nullptr) rtcReleaseScene(inst.alone);
    instances.clear();
    if (top != nullptr) rtcReleaseScene(top);
    top = nullptr;
  }

  // An instance of model_scene with x_w = R x_m + t.
  RTCGeometry NewInstance(RTCScene model_scene, const Eigen::Matrix3d& R,
                          const Eigen::Vector3d& t) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, model_scene);
    float xfm[12];  // column major 3x4: the columns of R, then t
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) xfm[3 * c + r] = static_cast<float>(R(r, c));
    for (int r = 0; r < 3; ++r) xfm[9 + r] = static_cast<float>(t[r]);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    rtcCommitGeometry(g);
    return g;
  }

  // The pixel box holding every labelled instance's bound region
  // (render::ProjectBound, as the amodal pass bounds its masks), clipped to
  // the image; the whole image when one of them is unbounded.
  render::PixelBox LabelledRegion(const ViewSpec& view) const {
    double u0 = view.width, v0 = view.height, u1 = -1, v1 = -1;
    for (const InstanceData& inst : instances) {
      if (inst.label < 0) continue;
      const render::BoundRegion r = render::ProjectBound(inst, view.camera);
      if (r.kind == render::BoundRegion::Kind::kUnbounded) return {0, 0, view.width, view.height};
      if (r.kind == render::BoundRegion::Kind::kBehind) continue;
      u0 = std::min(u0, r.u_lo);
      v0 = std::min(v0, r.v_lo);
      u1 = std::max(u1, r.u_hi);
      v1 = std::max(v1, r.v_hi);
    }
    u0 = std::max(u0, 0.0);
    v0 = std::max(v0, 0.0);
    u1 = std::min(u1, view.width - 1.0);
    v1 = std::min(v1, view.height - 1.0);
    if (u1 < u0 || v1 < v0) return {0, 0, 0, 0};
    return {static_cast<int>(u0), static_cast<int>(v0), static_cast<int>(u1 - u0) + 1,
            static_cast<int>(v1 - v0) + 1};
  }

  std::shared_ptr<const LinearImage> Texture(const std::string& path) {
    if (path[0] == '*') {
      warnings.push_back(path + ": embedded texture skipped (base colour used)");
      return nullptr;
    }
    auto it = textures.find(path);
    if (it != textures.end()) return it->second;
    auto image = std::make_shared<LinearImage>();
    std::string error;
    std::shared_ptr<const LinearImage> result;
    if (render::LoadLinearImage(path, image.get(), &error)) {
      result = image;
    } else {
      warnings.push_back(path + ": texture not loaded (" + error + "), base colour used");
    }
    textures[path] = result;
    return result;
  }
};

namespace {

void ErrorCallback(void* user, RTCError, const char* message) {
  static_cast<std::string*>(user)->assign(message ? message : "");
}

void ValidateMesh(const TriangleMesh& mesh) {
  const size_t n = mesh.positions.size();
  if (mesh.triangles.empty() || n == 0)
    throw BadInput("", "mesh", "a model needs vertices and triangles");
  for (const Eigen::Vector3d& p : mesh.positions)
    if (!p.allFinite()) throw BadInput("", "mesh.positions", "a vertex is not finite");
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || static_cast<size_t>(t[k]) >= n)
        throw BadInput("", "mesh.triangles",
                       "vertex index " + std::to_string(t[k]) + " out of range (" +
                           std::to_string(n) + " vertices)");
    }
  }
  auto check_size = [n](size_t size, const char* field) {
    if (size != 0 && size != n) throw BadInput("", field, "expected one entry per vertex");
  };
  check_size(mesh.normals.size(), "mesh.normals");
  check_size(mesh.uvs.size(), "mesh.uvs");
  check_size(mesh.colors.size(), "mesh.colors");
}

}  // namespace

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (impl_->device == nullptr)
    throw Error(Error::Kind::kFailure, "", "renderer", "Embree device creation failed");
  rtcSetDeviceErrorFunction(impl_->device, ErrorCallback, &impl_->last_error);
  SetLayout({});
}

Renderer::~Renderer() {
  impl_->ReleaseLayout();
  for (auto& m : impl_->models)
    if (m->scene != nullptr) rtcReleaseScene(m->scene);
  rtcReleaseDevice(impl_->device);
}

int Renderer::AddModel(const TriangleMesh& mesh) {
  ValidateMesh(mesh);
  auto model = std::make_unique<ModelData>();
  const size_t n = mesh.positions.size(), nt = mesh.triangles.size();
  RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 4 * sizeof(float), n));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
  if (vertices == nullptr || indices == nullptr) {
    rtcReleaseGeometry(g);
    impl_->Check("allocate a model's buffers");
  }
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) vertices[4 * i + k] = static_cast<float>(mesh.positions[i][k]);
    vertices[4 * i + 3] = 0.0f;
  }
  model->face_normals.resize(nt);
  for (size_t t = 0; t < nt; ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) indices[3 * t + k] = static_cast<unsigned>(tri[k]);
    const Eigen::Vector3d nrm = (mesh.positions[tri[1]] - mesh.positions[tri[0]])
                                    .cross(mesh.positions[tri[2]] - mesh.positions[tri[0]]);
    const double len = nrm.norm();
    model->face_normals[t] =
        (len > 0 ? Eigen::Vector3d(nrm / len) : Eigen::Vector3d::Zero()).cast<float>();
  }
  rtcCommitGeometry(g);
  model->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(model->scene, RTC_BUILD_QUALITY_HIGH);
  rtcAttachGeometryByID(model->scene, g, 0);
  rtcReleaseGeometry(g);
  rtcCommitScene(model->scene);
  impl_->Check("build a model's BVH");
  model->triangles = mesh.triangles;
  model->normals = mesh.normals;
  model->uvs = mesh.uvs;
  model->colors = mesh.colors;
  model->base_color = mesh.base_color;
  if (!mesh.texture_path.empty()) model->texture = impl_->Texture(mesh.texture_path);
  model->smooth_or_coloured =
      !model->normals.empty() || !model->colors.empty() || (model->texture && !model->uvs.empty());
  impl_->models.push_back(std::move(model));
  return static_cast<int>(impl_->models.size()) - 1;
}

void Renderer::SetLayout(const std::vector<RenderInstance>& instances) {
  std::set<int> labels;
  for (size_t i = 0; i < instances.size(); ++i) {
    const RenderInstance& in = instances[i];
    const std::string field = "instances[" + std::to_string(i) + "]";
    if (in.model < 0 || in.model >= static_cast<int>(impl_->models.size()))
      throw BadInput("", field + ".model", "unknown model handle " + std::to_string(in.model));
    if (!in.R_m2w.allFinite() || !in.t_m2w.allFinite() ||
        !(std::abs(in.R_m2w.determinant()) > 1e-12))
      throw BadInput("", field + ".R_m2w", "expected a finite invertible pose");
    if (in.label >= 0 && !labels.insert(in.label).second)
      throw BadInput("", field + ".label", "label " + std::to_string(in.label) + " used twice");
  }
  impl_->ReleaseLayout();
  impl_->top = rtcNewScene(impl_->device);
  for (size_t i = 0; i < instances.size(); ++i) {
    const RenderInstance& in = instances[i];
    RTCScene model_scene = impl_->models[in.model]->scene;
    InstanceData data;
    data.model = in.model;
    data.label = in.label;
    data.normal_m2w = in.R_m2w.inverse().transpose().cast<float>();
    data.bound = in.bound;
    if (!in.appearance.IsDefault())
      data.appearance = render::AppearanceTerms(in.appearance, in.R_m2w, in.t_m2w);
    // Compact ids: the instance's index is its geometry id (instID[0]).
    RTCGeometry g = impl_->NewInstance(model_scene, in.R_m2w, in.t_m2w);
    rtcAttachGeometryByID(impl_->top, g, static_cast<unsigned>(i));
    rtcReleaseGeometry(g);
    if (in.label >= 0) {
      // The same transform, alone in its scene: bitwise the same rays in
      // instance space as in the top-level scene.
      data.alone = rtcNewScene(impl_->device);
      RTCGeometry ga = impl_->NewInstance(model_scene, in.R_m2w, in.t_m2w);
      rtcAttachGeometryByID(data.alone, ga, 0);
      rtcReleaseGeometry(ga);
      rtcCommitScene(data.alone);
    }
    impl_->instances.push_back(data);
  }
  rtcCommitScene(impl_->top);
  impl_->Check("commit the layout");
}

Frame Renderer::Render(const ViewSpec& view) const {
  Frame frame;
  Render(view, &frame);
  return frame;
}

void Renderer::Render(const ViewSpec& view, Frame* out) const {
  const Eigen::Matrix3d& K = view.camera.K;
  if (view.width < 1 || view.height < 1 || view.width > 32768 || view.height > 32768)
    throw BadInput("", "view.width", "image size must be 1..32768 pixels");
  if (view.rgb_samples < 1 || view.rgb_samples > 8)
    throw BadInput("", "view.rgb_samples", "expected 1..8 samples per axis");
  if (!K.allFinite() || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1 || K(1, 0) != 0 ||
      !(K(0, 0) > 0) || !(K(1, 1) > 0))
    throw BadInput("", "view.camera.K", "expected [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  if (!view.camera.R_w2c.allFinite() || !view.camera.t_w2c.allFinite())
    throw BadInput("", "view.camera", "R_w2c and t_w2c must be finite");
  if (view.labelled_region_only && view.want_rgb)
    throw BadInput("", "view.labelled_region_only",
                   "traces part of the image: needs want_rgb = false");

  std::lock_guard<std::mutex> lock(impl_->render_mutex);
  std::shared_ptr<const LinearImage> bg_image;
  if (view.want_rgb && view.background.kind == Background::Kind::kImage) {
    const std::string& path = view.background.image_path;
    auto it = impl_->backgrounds.find(path);
    if (it == impl_->backgrounds.end()) {
      auto image = std::make_shared<LinearImage>();
      std::string error;
      if (!render::LoadLinearImage(path, image.get(), &error))
        throw BadInput(path, "background.image_path", "cannot read the image: " + error);
      it = impl_->backgrounds.emplace(path, image).first;
    }
    bg_image = it->second;
  }

  Frame& frame = *out;
  frame.width = view.width;
  frame.height = view.height;
  const size_t pixels = static_cast<size_t>(view.width) * view.height;
  frame.visible_label.resize(pixels);
  frame.depth.resize(pixels);
  frame.rgb.resize(view.want_rgb ? 3 * pixels : 0);
  render::SceneRef scene;
  scene.top = impl_->top;
  scene.models = &impl_->models;
  scene.instances = &impl_->instances;
  const render::RayGen rays(view.camera);
  render::BackgroundShader background(view.background, view.width, view.height, bg_image.get());
  if (view.want_rgb && view.background.kind != Background::Kind::kSolid) {
    const Background& b = view.background;
    const Background& last = impl_->last_background;
    const bool same = impl_->last_width == view.width && impl_->last_height == view.height &&
                      last.kind == b.kind && last.color == b.color && last.color2 == b.color2 &&
                      last.pattern_seed == b.pattern_seed && last.image_path == b.image_path;
    if (!same) {
      impl_->last_background = b;
      impl_->last_width = view.width;
      impl_->last_height = view.height;
      impl_->background_table_valid = false;
    } else if (!impl_->background_table_valid) {
      background.BuildPixelTable(&impl_->background_table);
      impl_->background_table_valid = true;
    }
    if (impl_->background_table_valid) background.UsePixelTable(impl_->background_table.data());
  }
  if (view.want_rgb && view.rgb_samples > 1) impl_->instance_scratch.resize(pixels);
  render::PixelBox region{0, 0, view.width, view.height};
  if (view.labelled_region_only) region = impl_->LabelledRegion(view);
  render::RenderVisiblePass(scene, view, rays, background, region, impl_->instance_scratch.data(),
                            &frame);
  if (view.want_amodal) {
    render::RenderAmodalPass(scene, view, rays, &frame);
  } else {
    frame.amodal.clear();
  }
}

const std::vector<std::string>& Renderer::Warnings() const { return impl_->warnings; }

}  // namespace occ
