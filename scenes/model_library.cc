#include "scenes/model_library.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "geometry/mvee.h"
#include "scenes/bundled_models.h"
#include "scenes/footprint.h"
#include "scenes/leaf.h"
#include "scenes/mesh_loader.h"
#include "scenes/variants.h"
#include "util/error.h"

namespace occ {
namespace {

constexpr int kFootprintPieces = 6;

const BundledModel* FindBundled(const std::string& name) {
  for (const BundledModel& m : BundledModels())
    if (m.name == name) return &m;
  return nullptr;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string DefaultUp(const std::string& source) {
  if (IsProceduralModel(source)) return "+z";
  if (FindBundled(source) != nullptr) return "+y";
  const std::string s = Lower(source);
  for (const char* ext : {".ply", ".stl"}) {
    const size_t n = std::strlen(ext);
    if (s.size() >= n && s.compare(s.size() - n, n, ext) == 0) return "+z";
  }
  return "+y";
}

// The file as loaded, and its name for messages.
Model LoadSource(const ModelSpec& spec, std::string* file) {
  const std::string& s = spec.source;
  if (IsProceduralModel(s)) {
    *file = "procedural:" + s;
    if (s == "fruit") return MakeFruit(FruitVariant(spec.variant));
    if (s == "cup") return MakeCup(CupVariant(spec.variant));
    return MakeLeaf(LeafVariant(spec.variant));
  }
  if (const BundledModel* b = FindBundled(s)) {
    *file = DefaultModelsDir() + "/" + b->path;
    return LoadBundledModel(s);
  }
  if (s.find('/') == std::string::npos && s.find('.') == std::string::npos) {
    std::string names;
    for (const BundledModel& m : BundledModels()) names += m.name + ", ";
    throw BadInput("", "source",
                   "unknown model '" + ShortValue(s) + "' (expected a bundled name: " + names +
                       "leaf, or the path of a mesh file)");
  }
  *file = s;
  return LoadModel(s);
}

// Appends src (which has normals) to dst; uvs and colours present on either
// side are kept, the other side's vertices filled with (0, 0) or their base
// colour; force_colors gives every vertex a colour.
void Append(const TriangleMesh& src, bool force_colors, TriangleMesh* dst) {
  const size_t n0 = dst->positions.size(), n = src.positions.size();
  const bool uv = !dst->uvs.empty() || !src.uvs.empty();
  const bool col = force_colors || !dst->colors.empty() || !src.colors.empty();
  if (uv && dst->uvs.empty()) dst->uvs.assign(n0, Eigen::Vector2f::Zero());
  if (col && dst->colors.empty()) dst->colors.assign(n0, dst->base_color);
  dst->positions.insert(dst->positions.end(), src.positions.begin(), src.positions.end());
  dst->normals.insert(dst->normals.end(), src.normals.begin(), src.normals.end());
  if (uv) {
    if (src.uvs.empty())
      dst->uvs.insert(dst->uvs.end(), n, Eigen::Vector2f::Zero());
    else
      dst->uvs.insert(dst->uvs.end(), src.uvs.begin(), src.uvs.end());
  }
  if (col) {
    if (src.colors.empty())
      dst->colors.insert(dst->colors.end(), n, src.base_color);
    else
      dst->colors.insert(dst->colors.end(), src.colors.begin(), src.colors.end());
  }
  const Eigen::Vector3i base = Eigen::Vector3i::Constant(static_cast<int>(n0));
  for (const Eigen::Vector3i& t : src.triangles) dst->triangles.push_back(t + base);
}

bool SameMaterial(const TriangleMesh& a, const TriangleMesh& b) {
  return a.texture_path == b.texture_path && a.base_color == b.base_color;
}

// 128-bit content hash (two SplitMix-chained lanes over 64-bit words).
class Hasher {
 public:
  void Add(const void* data, size_t bytes) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; i += 8) {
      uint64_t w = 0;
      std::memcpy(&w, p + i, std::min<size_t>(8, bytes - i));
      a_ = Mix(a_ ^ w);
      b_ = Mix(b_ + (w ^ 0x5851f42d4c957f2dULL));
    }
    a_ = Mix(a_ ^ bytes);
  }
  std::string Hex() const {
    char buf[33];
    std::snprintf(buf, sizeof(buf), "%016llx%016llx", static_cast<unsigned long long>(Mix(a_ ^ b_)),
                  static_cast<unsigned long long>(Mix(b_ + a_)));
    return buf;
  }

 private:
  static uint64_t Mix(uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  }
  uint64_t a_ = 0x243f6a8885a308d3ULL, b_ = 0x13198a2e03707344ULL;
};

std::string ContentHash(const TriangleMesh& m) {
  Hasher h;
  for (const Eigen::Vector3d& p : m.positions) h.Add(p.data(), 3 * sizeof(double));
  for (const Eigen::Vector3i& t : m.triangles) h.Add(t.data(), 3 * sizeof(int));
  return h.Hex();
}

}  // namespace

bool IsProceduralModel(const std::string& s) { return s == "fruit" || s == "cup" || s == "leaf"; }

Eigen::Matrix3d UpRotation(const std::string& up) {
  using Eigen::Vector3d;
  if (up == "+z") return Eigen::Matrix3d::Identity();
  // Exact entries (0, +-1): build from the images of the axes.
  auto from_cols = [](const Vector3d& x, const Vector3d& y) {
    Eigen::Matrix3d M;
    M.col(0) = x;
    M.col(1) = y;
    M.col(2) = x.cross(y);
    return M;
  };
  if (up == "+y") return from_cols(Vector3d::UnitX(), Vector3d::UnitZ());
  if (up == "-y") return from_cols(Vector3d::UnitX(), -Vector3d::UnitZ());
  if (up == "+x") return from_cols(Vector3d::UnitZ(), Vector3d::UnitY());
  if (up == "-x") return from_cols(-Vector3d::UnitZ(), Vector3d::UnitY());
  if (up == "-z") return from_cols(Vector3d::UnitX(), -Vector3d::UnitY());
  throw BadInput("", "up", "'" + up + "' is not an axis (expected +x, -x, +y, -y, +z or -z)");
}

std::shared_ptr<const LibraryModel> ModelLibrary::Get(const ModelSpec& spec) {
  ModelSpec s = spec;
  if (!std::isfinite(s.size_mm) || s.size_mm < 0) {
    throw BadInput(
        "", "size_mm",
        "expected a size in mm >= 0 (0 keeps the file's units), got " + std::to_string(s.size_mm));
  }
  if (!IsProceduralModel(s.source)) s.variant = 0;
  if (s.up.empty()) s.up = DefaultUp(s.source);
  UpRotation(s.up);  // validates
  char size[64];
  std::snprintf(size, sizeof(size), "%.17g", s.size_mm);
  const std::string key = s.source + '\n' + size + '\n' + std::to_string(s.variant) + '\n' + s.up;

  std::promise<std::shared_ptr<const LibraryModel>> promise;
  std::shared_future<std::shared_ptr<const LibraryModel>> future;
  bool owner = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = by_spec_.find(key);
    if (it == by_spec_.end()) {
      future = promise.get_future().share();
      by_spec_.emplace(key, future);
      owner = true;
    } else {
      future = it->second;
    }
  }
  if (owner) {
    try {
      promise.set_value(Build(s));
    } catch (...) {
      promise.set_exception(std::current_exception());
      std::lock_guard<std::mutex> lock(mutex_);
      by_spec_.erase(key);
    }
  }
  return future.get();
}

std::shared_ptr<const LibraryModel> ModelLibrary::Build(const ModelSpec& spec) {
  auto out = std::make_shared<LibraryModel>();
  LibraryModel& lm = *out;
  lm.spec = spec;
  Model model = LoadSource(spec, &lm.file);
  lm.up_rotation = UpRotation(spec.up);
  const Eigen::Matrix3f Rf = lm.up_rotation.cast<float>();

  // Upright, then scaled, then re-centred.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (TriangleMesh& p : model.parts) {
    if (p.normals.size() != p.positions.size()) SmoothNormals(&p);
    for (Eigen::Vector3d& v : p.positions) {
      v = lm.up_rotation * v;
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    for (Eigen::Vector3f& n : p.normals) n = Rf * n;
  }
  const double longest = (hi - lo).maxCoeff();
  if (!(longest > 0) || !std::isfinite(longest)) {
    throw BadInput(lm.file, "vertices", "the mesh has no extent");
  }
  lm.scale = spec.size_mm > 0 ? spec.size_mm / longest : 1.0;
  lo = Eigen::Vector3d::Constant(INFINITY);
  hi = -lo;
  for (TriangleMesh& p : model.parts) {
    for (Eigen::Vector3d& v : p.positions) {
      v *= lm.scale;
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  }
  const Eigen::Vector3d shift(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z());
  // Rounded to float, as the models' PLY files store them and Embree renders
  // them: the MVEE, hull and footprint are then those of the written model,
  // so `annotate --bop` on a generated dataset recomputes the same MVEE.
  for (TriangleMesh& p : model.parts)
    for (Eigen::Vector3d& v : p.positions) v = (v - shift).cast<float>().cast<double>();

  // One part per material, in order of first appearance.
  for (const TriangleMesh& p : model.parts) {
    auto it = std::find_if(lm.parts.begin(), lm.parts.end(),
                           [&](const TriangleMesh& q) { return SameMaterial(p, q); });
    if (it == lm.parts.end()) {
      lm.parts.emplace_back();
      lm.parts.back().base_color = p.base_color;
      lm.parts.back().texture_path = p.texture_path;
      it = lm.parts.end() - 1;
    }
    Append(p, false, &*it);
  }
  if (lm.parts.size() == 1) {
    lm.mesh = lm.parts[0];
  } else {
    lm.mesh.base_color = lm.parts[0].base_color;
    for (const TriangleMesh& p : lm.parts) Append(p, true, &lm.mesh);
  }
  lm.bbox_min = Eigen::Vector3d::Constant(INFINITY);
  lm.bbox_max = -lm.bbox_min;
  for (const Eigen::Vector3d& v : lm.mesh.positions) {
    lm.bbox_min = lm.bbox_min.cwiseMin(v);
    lm.bbox_max = lm.bbox_max.cwiseMax(v);
  }
  lm.content_hash = ContentHash(lm.mesh);

  std::shared_ptr<const Hull> hull;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = by_hash_.find(lm.content_hash);
    if (it != by_hash_.end()) hull = it->second;
  }
  if (hull == nullptr) {
    auto h = std::make_shared<Hull>();
    try {
      h->mvee = ComputeMvee(lm.mesh.positions).ellipsoid;
      for (int i : ConvexHullVertices(lm.mesh.positions)) h->hull.push_back(lm.mesh.positions[i]);
    } catch (const Error& e) {
      throw e.WithFile(lm.file);
    }
    double d2 = 0;
    for (size_t i = 0; i < h->hull.size(); ++i)
      for (size_t j = i + 1; j < h->hull.size(); ++j)
        d2 = std::max(d2, (h->hull[i] - h->hull[j]).squaredNorm());
    h->diameter = std::sqrt(d2);
    std::lock_guard<std::mutex> lock(mutex_);
    hull = by_hash_.emplace(lm.content_hash, std::move(h)).first->second;
  }
  lm.mvee = hull->mvee;
  lm.hull = hull->hull;
  lm.diameter = hull->diameter;
  lm.footprint = FootprintPieces(lm.mesh, kFootprintPieces);
  return out;
}

}  // namespace occ
