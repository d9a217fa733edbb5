#include "dataset/models.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "dataset/atomic_io.h"
#include "dataset/ellipse_gt.h"
#include "dataset/json_util.h"
#include "dataset/layout.h"
#include "util/error.h"

namespace occ {

namespace {

constexpr const char* kAxisNames[3] = {"x", "y", "z"};

void AppendLE32(std::string* out, uint32_t v) {
  const char b[4] = {static_cast<char>(v & 0xff), static_cast<char>((v >> 8) & 0xff),
                     static_cast<char>((v >> 16) & 0xff), static_cast<char>((v >> 24) & 0xff)};
  out->append(b, 4);
}

void AppendFloat(std::string* out, float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, 4);
  AppendLE32(out, bits);
}

void AppendByte(std::string* out, uint8_t b) { out->push_back(static_cast<char>(b)); }

[[noreturn]] void PlyFail(const std::string& message) { throw Failure("PLY: " + message); }

}  // namespace

std::string EncodeModelsInfo(const ModelsInfo& models) {
  const JsonOut out(kModelsInfoName);
  std::vector<std::pair<std::string, Json>> members;
  for (const auto& [obj_id, m] : models) {
    const std::string key = std::to_string(obj_id);
    if (obj_id < 1) out.Fail(key, "obj_id must be >= 1");
    Json j;
    if (m.category.empty()) out.Fail(key + ".category", "expected a category");
    j["category"] = m.category;
    j["diameter"] = out.Number(m.diameter, key + ".diameter");
    for (int k = 0; k < 3; ++k) {
      const std::string min = std::string("min_") + kAxisNames[k];
      const std::string size = std::string("size_") + kAxisNames[k];
      j[min] = out.Number(m.min[k], key + "." + min);
      j[size] = out.Number(m.size[k], key + "." + size);
    }
    j["mvee"] = EllipsoidToJson(m.mvee, out, key + ".mvee");
    members.emplace_back(key, std::move(j));
  }
  return DumpMemberLines(members);
}

ModelsInfo DecodeModelsInfo(const std::string& text, const std::string& file) {
  const Json root = ParseJson(text, file);
  ModelsInfo out;
  for (const auto& [obj_id, f] : JsonField(root, file).IdMembers()) {
    if (obj_id < 1) {
      throw BadInput(file, f.path(), "expected obj_id keys >= 1");
    }
    ModelInfo m;
    const std::optional<JsonField> category = f.Find("category");
    if (!category) {
      throw BadInput(file, f.path() + ".category",
                     "missing: every model has a category (its group: duck, "
                     "cup, ...); datasets generated before categories existed "
                     "(occbench before 2026-12-17) have none: regenerate the "
                     "dataset");
    }
    m.category = category->String();
    if (m.category.empty()) category->Fail("a non-empty category name");
    const JsonField diameter = f["diameter"];
    m.diameter = diameter.Number();
    if (!(m.diameter > 0)) diameter.Fail("a positive number");
    for (int k = 0; k < 3; ++k) {
      m.min[k] = f[std::string("min_") + kAxisNames[k]].Number();
      const JsonField size = f[std::string("size_") + kAxisNames[k]];
      m.size[k] = size.Number();
      if (!(m.size[k] >= 0)) size.Fail("a non-negative number");
    }
    m.mvee = EllipsoidFromJson(f["mvee"]);
    out.emplace(obj_id, m);
  }
  return out;
}

ModelsInfo ReadModelsInfo(const std::filesystem::path& path) {
  return DecodeModelsInfo(ReadFileBytes(path), path.string());
}

ModelCategories CategoriesOf(const ModelsInfo& models) {
  ModelCategories out;
  for (const auto& [obj_id, m] : models) out[obj_id] = m.category;
  return out;
}

ModelCategories ReadModelCategories(const std::filesystem::path& root) {
  return CategoriesOf(ReadModelsInfo(ModelsInfoPath(root)));
}

std::string EncodePly(const PlyMesh& mesh) {
  const size_t n = mesh.positions.size();
  const bool has_normals = !mesh.normals.empty();
  const bool has_colors = !mesh.colors.empty();
  const bool has_uvs = !mesh.uvs.empty();
  if ((has_normals && mesh.normals.size() != n) || (has_colors && mesh.colors.size() != n) ||
      (has_uvs && mesh.uvs.size() != n)) {
    PlyFail("normals, colours and UVs must be empty or one per vertex");
  }
  if (mesh.texture_file.find_first_of("\n\r \t") != std::string::npos) {
    PlyFail("texture file name must not contain white space");
  }
  std::string header = "ply\nformat binary_little_endian 1.0\n";
  if (!mesh.texture_file.empty()) {
    header += "comment TextureFile " + mesh.texture_file + "\n";
  }
  header += "element vertex " + std::to_string(n) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (has_normals) {
    header += "property float nx\nproperty float ny\nproperty float nz\n";
  }
  if (has_colors) {
    header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  }
  if (has_uvs) header += "property float texture_u\nproperty float texture_v\n";
  header += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  header += "property list uchar int vertex_indices\nend_header\n";

  size_t vertex_bytes = 12 + (has_normals ? 12 : 0) + (has_colors ? 3 : 0) + (has_uvs ? 8 : 0);
  std::string out = header;
  out.reserve(header.size() + n * vertex_bytes + mesh.triangles.size() * 13);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = mesh.positions[i];
    if (!p.allFinite()) PlyFail("vertex " + std::to_string(i) + " not finite");
    for (int k = 0; k < 3; ++k) AppendFloat(&out, static_cast<float>(p[k]));
    if (has_normals) {
      if (!mesh.normals[i].allFinite()) PlyFail("normal not finite");
      for (int k = 0; k < 3; ++k) AppendFloat(&out, mesh.normals[i][k]);
    }
    if (has_colors) {
      for (int k = 0; k < 3; ++k) {
        const float c = mesh.colors[i][k];
        if (!std::isfinite(c)) PlyFail("colour not finite");
        AppendByte(&out, static_cast<uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255)));
      }
    }
    if (has_uvs) {
      if (!mesh.uvs[i].allFinite()) PlyFail("UV not finite");
      AppendFloat(&out, mesh.uvs[i][0]);
      AppendFloat(&out, mesh.uvs[i][1]);
    }
  }
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    AppendByte(&out, 3);
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[f][k];
      if (v < 0 || static_cast<size_t>(v) >= n) {
        PlyFail("triangle " + std::to_string(f) + " has index " + std::to_string(v) +
                " outside [0, " + std::to_string(n) + ")");
      }
      AppendLE32(&out, static_cast<uint32_t>(v));
    }
  }
  return out;
}

}  // namespace occ
