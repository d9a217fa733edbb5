// The model library: meshes (a bundled name, a procedural generator or any
// file assimp reads) turned upright, scaled to a size in millimetres and
// re-centred, with their MVEE, convex hull and BOP fields computed once.
//
// Model frame (what every LibraryModel is in): millimetres, +z up, x and y
// centred on the axis-aligned bounding box, the lowest vertex at z = 0, so a
// model placed with R = I, t = (x, y, 0) rests on the plane z = 0.
//
// Up axes: assimp hands Collada files over Y-up (it converts <up_axis>), and
// OBJ, glTF and FBX are Y-up by convention, so those files have +y up; PLY
// and STL (BOP models, scanners) have +z up; the procedural models are +z up.
// The bundled duck, spider, teapot and Wuson are +y up (checked on their
// vertex ranges). ModelSpec::up overrides the default.
//
// Parts: `parts` holds one TriangleMesh per material (diffuse texture and base
// colour), parts of the file with the same material merged, attributes kept
// (normals, uvs, colours; a part without one gets smooth normals, uv (0, 0)
// or its base colour). `mesh` merges all parts into one TriangleMesh; when
// the parts differ in material it keeps no texture and carries each part's
// base colour as vertex colours (vertex colours of the file win). A renderer
// that handles one texture per mesh adds every entry of `parts` with the same
// pose (textures kept), or `mesh` alone (one BVH, colours only).
//
// Caching: models by spec (the same spec returns the same object); MVEE,
// hull and diameter by the content hash of the scaled mesh (positions and
// triangles), so specs that give the same geometry share the computation.
// In memory only. Get() is thread-safe; different specs load concurrently.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "geometry/ellipsoid.h"
#include "scenes/mesh.h"

namespace occ {

struct ModelSpec {
  // A bundled name (duck, spider, teapot, wuson, fruit, cup, leaf) or a path
  // to any mesh file assimp reads.
  std::string source;
  // Longest side of the axis-aligned bounding box after scaling, in mm
  // (0 keeps the file's units, taken as mm).
  double size_mm = 0;
  // Procedural sources (fruit, cup, leaf): shape variant, 0 = default shape
  // (scenes/variants.h). Ignored for meshes from files.
  uint64_t variant = 0;
  // The file's up axis: "" (default, see above), "+x", "-x", "+y", "-y",
  // "+z" or "-z".
  std::string up;
};

struct LibraryModel {
  ModelSpec spec;                   // as resolved (variant 0 for files)
  std::string file;                 // the mesh file, "procedural:NAME" otherwise
  std::vector<TriangleMesh> parts;  // one per material, model frame (mm)
  TriangleMesh mesh;                // all parts merged (see above)
  double scale = 1;                 // mm per file unit applied
  Eigen::Matrix3d up_rotation = Eigen::Matrix3d::Identity();  // file -> up
  std::string content_hash;           // 32 hex digits over positions, triangles
  Ellipsoid mvee;                     // of all vertices, model frame
  std::vector<Eigen::Vector3d> hull;  // convex hull vertices
  // Seen from above: convex pieces covering every vertex's x, y, one per
  // connected component, merged down to 6 (scenes/footprint.h).
  std::vector<std::vector<Eigen::Vector2d>> footprint;
  double diameter = 0;  // max distance between two vertices (BOP), exact
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();  // BOP min_x, y, z
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();  // min + size_x, y, z
};

// The rotation that takes the axis `up` ("+y" ...) to +z (a proper rotation;
// "+z" gives I). Throws occ::Error kBadInput (field "up") for other text.
Eigen::Matrix3d UpRotation(const std::string& up);

// True for the procedural sources (fruit, cup, leaf), made by our own code;
// every other source is a bundled model or a mesh file.
bool IsProceduralModel(const std::string& source);

class ModelLibrary {
 public:
  // Loads and prepares (or returns the cached) model. Throws occ::Error
  // kBadInput for an unknown name, an unreadable or degenerate mesh (naming
  // the file), a bad size_mm (field "size_mm") or up (field "up"); a failed
  // spec is not cached.
  std::shared_ptr<const LibraryModel> Get(const ModelSpec& spec);

 private:
  struct Hull {
    Ellipsoid mvee;
    std::vector<Eigen::Vector3d> hull;
    double diameter = 0;
  };
  std::shared_ptr<const LibraryModel> Build(const ModelSpec& spec);

  std::mutex mutex_;
  std::map<std::string, std::shared_future<std::shared_ptr<const LibraryModel>>> by_spec_;
  std::map<std::string, std::shared_ptr<const Hull>> by_hash_;
};

}  // namespace occ
