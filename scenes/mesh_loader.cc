#include "scenes/mesh_loader.h"

#include <assimp/ai_assert.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Dense>
#include <algorithm>
#include <assimp/DefaultLogger.hpp>
#include <assimp/Importer.hpp>
#include <assimp/LogStream.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <stdexcept>

#include "scenes/mesh_precheck.h"
#include "util/error.h"

namespace occ {
namespace {

Eigen::Matrix4d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return out;
}

void ReadMaterial(const aiScene& scene, const aiMesh& mesh, const std::filesystem::path& dir,
                  TriangleMesh* out) {
  if (mesh.mMaterialIndex >= scene.mNumMaterials) return;
  const aiMaterial* mat = scene.mMaterials[mesh.mMaterialIndex];
  aiColor4D diffuse;
  if (mat->Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) == AI_SUCCESS && std::isfinite(diffuse.r) &&
      std::isfinite(diffuse.g) && std::isfinite(diffuse.b)) {
    out->base_color =
        Eigen::Vector3f(diffuse.r, diffuse.g, diffuse.b).cwiseMax(0.0f).cwiseMin(1.0f);
  }
  aiString tex;
  if (mat->GetTextureCount(aiTextureType_DIFFUSE) > 0 &&
      mat->GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS && tex.length > 0) {
    std::string name = tex.C_Str();
    // "*N" names an embedded texture; kept as is for the renderer. Files
    // written on Windows use backslashes ("..\\tex\\a.jpg").
    if (name[0] != '*') {
      std::replace(name.begin(), name.end(), '\\', '/');
      out->texture_path = (dir / name).lexically_normal().string();
    } else {
      out->texture_path = name;
    }
  }
}

// One part per (mesh, node) with the node's accumulated transform applied.
// Faces that are not triangles (points, lines) are skipped; an index out of
// range is bad input, since a malformed file may pass assimp's validation.
bool AppendPart(const std::string& path, const aiScene& scene, const aiMesh& mesh,
                const Eigen::Matrix4d& T, const std::filesystem::path& dir, TriangleMesh* part) {
  const unsigned n = mesh.mNumVertices;
  if (n == 0 || mesh.mVertices == nullptr) return false;
  const Eigen::Matrix3d L = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  const Eigen::Matrix3d N = L.inverse().transpose();
  part->positions.resize(n);
  for (unsigned i = 0; i < n; ++i) {
    const aiVector3D& v = mesh.mVertices[i];
    part->positions[i] = L * Eigen::Vector3d(v.x, v.y, v.z) + t;
  }
  if (mesh.mNormals != nullptr && N.allFinite()) {
    part->normals.resize(n);
    for (unsigned i = 0; i < n; ++i) {
      const aiVector3D& v = mesh.mNormals[i];
      Eigen::Vector3d w = N * Eigen::Vector3d(v.x, v.y, v.z);
      const double len = w.norm();
      part->normals[i] = (len > 0 ? w / len : w).cast<float>();
    }
    // A file's normals that are not finite (NaN in Q3D/earth.q3o) would
    // reach the models' PLY files and the shading: the part's normals are
    // then computed from its faces instead, as for a file without normals.
    for (const Eigen::Vector3f& w : part->normals) {
      if (!w.allFinite()) {
        part->normals.clear();
        break;
      }
    }
  }
  if (mesh.mTextureCoords[0] != nullptr) {
    part->uvs.resize(n);
    for (unsigned i = 0; i < n; ++i)
      part->uvs[i] = Eigen::Vector2f(mesh.mTextureCoords[0][i].x, mesh.mTextureCoords[0][i].y);
  }
  if (mesh.mColors[0] != nullptr) {
    part->colors.resize(n);
    for (unsigned i = 0; i < n; ++i)
      part->colors[i] =
          Eigen::Vector3f(mesh.mColors[0][i].r, mesh.mColors[0][i].g, mesh.mColors[0][i].b);
  }
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (face.mNumIndices != 3 || face.mIndices == nullptr) continue;
    const unsigned a = face.mIndices[0], b = face.mIndices[1], c = face.mIndices[2];
    if (a >= n || b >= n || c >= n) {
      throw BadInput(path, "faces",
                     "mesh '" + std::string(mesh.mName.C_Str()) + "' face " + std::to_string(f) +
                         " references vertex " + std::to_string(std::max({a, b, c})) + " of " +
                         std::to_string(n));
    }
    part->triangles.emplace_back(a, b, c);
  }
  ReadMaterial(scene, mesh, dir, part);
  return !part->triangles.empty();
}

// Collects assimp's warnings during one import. Some mean that assimp threw
// geometry away (faces with out-of-range indices, say) and still returned a
// scene: occbench refuses such a file rather than use a silently patched one.
class WarningCollector : public Assimp::LogStream {
 public:
  explicit WarningCollector(std::string* first) : first_(first) {}
  void write(const char* message) override {
    const std::string m(message);
    const bool lost_data =
        m.find("out-of-range") != std::string::npos || m.find("were dropped") != std::string::npos;
    if (lost_data && first_->empty()) {
      *first_ = m.substr(m.find(':') == std::string::npos ? 0 : m.find(':') + 1);
      while (!first_->empty() && (first_->back() == '\n' || first_->back() == ' '))
        first_->pop_back();
      while (!first_->empty() && first_->front() == ' ') first_->erase(0, 1);
    }
  }

 private:
  std::string* first_;
};

// assimp's logger is process-global: imports that watch it are serialised.
std::mutex& ImportMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

Model LoadModel(const std::string& path) {
  std::error_code ec;
  if (path.size() > 4096) {  // PATH_MAX: no such file, and not echoed whole
    throw BadInput(ShortValue(path), "", "no such mesh file (a path past 4096 bytes)");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw BadInput(path, "", "no such mesh file");
  }
  CheckMeshHeader(path);  // counts the file cannot hold: refused unread
  Assimp::Importer importer;
  // Points and lines are dropped at import; only triangles are geometry.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_SortByPType |
                         aiProcess_JoinIdenticalVertices | aiProcess_ValidateDataStructure;
  const aiScene* scene = nullptr;
  std::string lost_data;
  {
    std::lock_guard<std::mutex> lock(ImportMutex());
    Assimp::DefaultLogger::create("", Assimp::Logger::NORMAL, 0);
    auto* collector = new WarningCollector(&lost_data);  // owned by assimp
    Assimp::DefaultLogger::get()->attachStream(collector,
                                               Assimp::Logger::Warn | Assimp::Logger::Err);
    try {
      scene = importer.ReadFile(path, flags);
    } catch (const std::exception& e) {
      Assimp::DefaultLogger::kill();
      throw BadInput(path, "", std::string("assimp could not read it: ") + e.what());
    }
    Assimp::DefaultLogger::kill();
  }
  if (scene != nullptr && !lost_data.empty()) {
    throw BadInput(path, "faces", "assimp dropped part of the file (" + lost_data + ")");
  }
  if (scene == nullptr) {
    throw BadInput(path, "", std::string("assimp could not read it: ") + importer.GetErrorString());
  }
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 || scene->mRootNode == nullptr) {
    throw BadInput(path, "", "assimp read an incomplete scene (no geometry)");
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  Model model;
  model.source = path;
  // Node graphs from broken files may be cyclic: bound depth and visits.
  constexpr int kMaxDepth = 256;
  constexpr int kMaxVisits = 1 << 20;
  int visits = 0;
  std::function<void(const aiNode*, const Eigen::Matrix4d&, int)> visit =
      [&](const aiNode* node, const Eigen::Matrix4d& parent, int depth) {
        if (node == nullptr || depth > kMaxDepth || ++visits > kMaxVisits) return;
        const Eigen::Matrix4d T = parent * ToEigen(node->mTransformation);
        for (unsigned k = 0; k < node->mNumMeshes; ++k) {
          const unsigned m = node->mMeshes[k];
          if (m >= scene->mNumMeshes || scene->mMeshes[m] == nullptr) continue;
          TriangleMesh part;
          if (AppendPart(path, *scene, *scene->mMeshes[m], T, dir, &part))
            model.parts.push_back(std::move(part));
        }
        for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], T, depth + 1);
      };
  visit(scene->mRootNode, Eigen::Matrix4d::Identity(), 0);
  if (model.parts.empty()) {
    throw BadInput(path, "meshes", "the file holds no triangle geometry");
  }
  for (const TriangleMesh& p : model.parts) {
    for (const Eigen::Vector3d& v : p.positions) {
      if (!v.allFinite()) {
        throw BadInput(path, "vertices", "a vertex has a non-finite coordinate");
      }
    }
  }
  return model;
}

}  // namespace occ

// assimp 5.2 (Debian) keeps its internal assertions and a failed one aborts
// the process: found by fuzz_mesh, a mangled PLY fails "numOut !=
// pMesh->mNumFaces" in TriangulateProcess.cpp and `occbench mvee` died of
// SIGABRT. Defined here, this takes the place of assimp's own (libassimp
// calls it through its PLT) and throws instead: Importer::ReadFile turns the
// exception into a failed import, which LoadModel reports as bad input.
namespace Assimp {
void aiAssertViolation(const char* failedExpression, const char* file, int line) {
  throw std::runtime_error(std::string("assimp failed its own check '") + failedExpression + "' (" +
                           file + ":" + std::to_string(line) + ")");
}
}  // namespace Assimp
