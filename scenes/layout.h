// Cluster layouts: placing library models in the world (mm, +z up) without
// interpenetration, as a pure function of the Rng handed in.
//
// Kinds and their no-interpenetration guarantee:
// - table: objects upright (R = yaw about z) resting on the plane z = 0; the
//   convex pieces of their footprints (LibraryModel::footprint, one per
//   connected component of the mesh) are kept at least gap_mm apart by a
//   separating-axis test. A component lies in the prism over its piece, so
//   the meshes are disjoint. (Conservative: the wedge between a cup's body and
//   handle stays empty.) Compact packing slides each object from
//   outside towards the centre until it touches, in `candidates` random
//   directions and yaws, and keeps the most central (dense, round clusters,
//   as the cups preset needs); uniform packing draws positions in the disc.
// - pile: objects in random orientations dropped one by one from above at a
//   random point of a disc, coming to rest on the plane (their lowest hull
//   vertex at z = 0) or on an earlier object's MVEE; of `candidates` drops the
//   lowest is kept, so the pile spreads before it grows. MVEEs are kept
//   disjoint (scaled by 1 + margin), and every mesh lies inside its MVEE.
// - canopy: fruit (the items) at random points of a box with random
//   orientations, MVEEs disjoint; then leaf occluders (unannotated) in the box
//   grown by leaf_margin_mm, randomly oriented. A leaf may touch a fruit but no
//   triangle of it meets a fruit's MVEE (exact triangle-ellipsoid test), and
//   leaves' MVEEs are kept disjoint from each other when leaves_separate.
// Objects that cannot be placed after bounded retries throw occ::Error
// kBadInput with the field of the parameter to change (prefixed by
// LayoutParams::field, e.g. "layout.radius_mm").
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/ellipsoid.h"
#include "scenes/mesh.h"
#include "scenes/model_library.h"
#include "util/random.h"

namespace occ {

enum class Role { kTarget, kDistractor, kOccluder };
const char* ToString(Role role);

struct LayoutItem {
  const LibraryModel* model = nullptr;  // not owned; must outlive the layout
  int count = 1;
  Role role = Role::kTarget;  // kTarget or kDistractor
};

enum class LayoutKind { kTable, kPile, kCanopy };

struct TableParams {
  double radius_mm = 250;  // every footprint inside this disc about the origin
  double gap_mm = 1;       // least distance between two footprints
  bool compact = true;     // slide towards the centre (else uniform)
  int candidates = 8;      // compact: slides tried, the most central kept
};

struct PileParams {
  double radius_mm = 80;  // drop points (MVEE centres' x, y) in this disc
  int candidates = 4;     // drops tried per object, the lowest kept
};

struct CanopyParams {
  Eigen::Vector3d center = Eigen::Vector3d(0, 0, 0);
  Eigen::Vector3d half_extent_mm = Eigen::Vector3d(120, 120, 120);  // box
  // Fruit: angle between the model's +z and world +z at most this (pi: any
  // orientation; small: hanging stem up).
  double max_tilt_rad = 3.14159265358979323846;
  int leaves = 20;
  const LibraryModel* leaf = nullptr;  // the leaf model (needed if leaves > 0)
  double leaf_margin_mm = -1;          // < 0: the leaf's longest MVEE semi-axis
  bool leaves_separate = true;
};

struct LayoutParams {
  LayoutKind kind = LayoutKind::kTable;
  TableParams table;
  PileParams pile;
  CanopyParams canopy;
  double margin = 1e-3;  // MVEEs scaled by 1 + margin must not meet
  // Place the targets before the distractors (table: compact packing puts
  // them in the middle, so the distractors occlude them from most sides).
  bool targets_first = false;
  int max_attempts = 300;  // draws per object before a restart
  int max_restarts = 8;    // whole-layout redraws before giving up
  // Ground plane (table and pile; never canopy): a thin box, top at z = 0.
  bool ground_plane = true;
  double plane_half_size_mm = 1500;
  Eigen::Vector3f plane_color = Eigen::Vector3f(0.55f, 0.45f, 0.35f);
  std::string field = "layout";  // prefix of error fields
};

struct PlacedObject {
  int model = 0;  // index into Layout::models
  Role role = Role::kTarget;
  bool annotated = true;  // targets and distractors; not occluders
  Eigen::Matrix3d R_m2w = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_m2w = Eigen::Vector3d::Zero();  // mm
  Ellipsoid mvee_w;                                 // the model's MVEE in world coordinates
};

struct Layout {
  // The items' models in item order, then the leaf (canopy with leaves).
  std::vector<const LibraryModel*> models;
  // The items' instances in item order (all of item 0 first), then the
  // occluders. Placement order is shuffled; this order is not.
  std::vector<PlacedObject> objects;
  // Unannotated static geometry in world coordinates (the ground plane).
  std::vector<TriangleMesh> statics;
};

// Validates the parameters and places the items (see above).
Layout MakeLayout(const std::vector<LayoutItem>& items, const LayoutParams& params, Rng* rng);

// Canopy: replaces the leaves with newly drawn ones (per-view occluders);
// other kinds: nothing to redraw.
void RedrawOccluders(const LayoutParams& params, Rng* rng, Layout* layout);

// Centre of the axis-aligned box around the annotated instances' MVEEs (a
// look-at target).
Eigen::Vector3d ClusterCentre(const Layout& layout);

// World MVEEs of the annotated instances, in object order.
std::vector<Ellipsoid> AnnotatedMvees(const Layout& layout);

// The ellipsoid e (model frame) under x_w = R x + t.
Ellipsoid TransformEllipsoid(const Ellipsoid& e, const Eigen::Matrix3d& R,
                             const Eigen::Vector3d& t);

// A rotation drawn uniformly (Shoemake), and one whose +z lies within
// max_tilt of +z (uniform on that cap) with a uniform yaw.
Eigen::Matrix3d RandomRotation(Rng* rng);
Eigen::Matrix3d RandomTiltedRotation(double max_tilt, Rng* rng);

}  // namespace occ
