#include "scenes/layout.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>

#include "scenes/layout_kinds.h"
#include "util/error.h"

namespace occ {
namespace {

constexpr double kTwoPi = 6.283185307179586;

bool Finite(double x) { return std::isfinite(x); }

void Require(bool ok, const LayoutParams& p, const std::string& name, const std::string& expected) {
  if (!ok) throw BadInput("", p.field + "." + name, "expected " + expected);
}

void Validate(const std::vector<LayoutItem>& items, const LayoutParams& p) {
  int total = 0;
  for (size_t i = 0; i < items.size(); ++i) {
    const std::string item = "objects[" + std::to_string(i) + "]";
    if (items[i].model == nullptr) throw Failure("layout: " + item + " has no model");
    Require(items[i].count >= 0, p, item + ".count", "a count >= 0");
    Require(items[i].role != Role::kOccluder, p, item + ".role", "target or distractor");
    total += items[i].count;
  }
  Require(total > 0, p, "objects", "at least one object to place");
  Require(Finite(p.margin) && p.margin >= 0, p, "margin", "a margin >= 0");
  Require(p.max_attempts >= 1, p, "max_attempts", "at least 1");
  Require(p.max_restarts >= 0, p, "max_restarts", "a count >= 0");
  Require(Finite(p.plane_half_size_mm) && p.plane_half_size_mm > 0, p, "plane_half_size_mm",
          "a size in mm > 0");
  switch (p.kind) {
    case LayoutKind::kTable:
      Require(Finite(p.table.radius_mm) && p.table.radius_mm > 0, p, "radius_mm",
              "a radius in mm > 0");
      Require(Finite(p.table.gap_mm) && p.table.gap_mm >= 0, p, "gap_mm", "a gap in mm >= 0");
      Require(p.table.candidates >= 1, p, "candidates", "at least 1");
      break;
    case LayoutKind::kPile:
      Require(Finite(p.pile.radius_mm) && p.pile.radius_mm >= 0, p, "radius_mm",
              "a radius in mm >= 0");
      Require(p.pile.candidates >= 1, p, "candidates", "at least 1");
      break;
    case LayoutKind::kCanopy: {
      const CanopyParams& c = p.canopy;
      Require(c.center.allFinite(), p, "center", "a finite point (mm)");
      Require(c.half_extent_mm.allFinite() && c.half_extent_mm.minCoeff() >= 0, p, "half_extent_mm",
              "half extents in mm >= 0");
      Require(Finite(c.max_tilt_rad) && c.max_tilt_rad >= 0, p, "max_tilt_rad",
              "an angle >= 0 (rad)");
      Require(c.leaves >= 0, p, "leaves", "a count >= 0");
      Require(c.leaves == 0 || c.leaf != nullptr, p, "leaf", "a leaf model when leaves > 0");
      Require(Finite(c.leaf_margin_mm), p, "leaf_margin_mm", "a finite margin");
      break;
    }
  }
}

std::string Fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", x);
  return buf;
}

// A thin box, its top face at z = 0, 4 vertices per face (flat normals).
TriangleMesh GroundPlane(const LayoutParams& p) {
  TriangleMesh m;
  const double h = p.plane_half_size_mm, d = std::min(10.0, h);
  const Eigen::Vector3d lo(-h, -h, -d), hi(h, h, 0);
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = sign;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int base = static_cast<int>(m.positions.size());
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3d q;
        q[axis] = sign > 0 ? hi[axis] : lo[axis];
        q[u] = (k == 1 || k == 2) ? hi[u] : lo[u];
        q[v] = (k >= 2) ? hi[v] : lo[v];
        m.positions.push_back(q);
        m.normals.push_back(n.cast<float>());
      }
      // (u, v) is right-handed about +axis: counter-clockwise for sign > 0.
      if (sign > 0) {
        m.triangles.emplace_back(base, base + 1, base + 2);
        m.triangles.emplace_back(base, base + 2, base + 3);
      } else {
        m.triangles.emplace_back(base, base + 2, base + 1);
        m.triangles.emplace_back(base, base + 3, base + 2);
      }
    }
  }
  m.base_color = p.plane_color;
  return m;
}

std::string KindName(LayoutKind k) {
  return k == LayoutKind::kTable ? "table" : k == LayoutKind::kPile ? "pile" : "canopy";
}

int LeafIndex(Layout* layout, const LibraryModel* leaf) {
  for (size_t i = 0; i < layout->models.size(); ++i)
    if (layout->models[i] == leaf) return static_cast<int>(i);
  layout->models.push_back(leaf);
  return static_cast<int>(layout->models.size()) - 1;
}

}  // namespace

const char* ToString(Role role) {
  switch (role) {
    case Role::kTarget:
      return "target";
    case Role::kDistractor:
      return "distractor";
    case Role::kOccluder:
      return "occluder";
  }
  return "?";
}

Ellipsoid TransformEllipsoid(const Ellipsoid& e, const Eigen::Matrix3d& R,
                             const Eigen::Vector3d& t) {
  Ellipsoid out = e;
  out.center = R * e.center + t;
  out.R = R * e.R;
  return out;
}

Eigen::Matrix3d RandomRotation(Rng* rng) {
  const double u1 = rng->Uniform(), u2 = rng->Uniform(), u3 = rng->Uniform();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  const Eigen::Quaterniond q(b * std::cos(kTwoPi * u3), a * std::sin(kTwoPi * u2),
                             a * std::cos(kTwoPi * u2), b * std::sin(kTwoPi * u3));
  return q.normalized().toRotationMatrix();
}

Eigen::Matrix3d RandomTiltedRotation(double max_tilt, Rng* rng) {
  const double c_min = std::cos(std::min(max_tilt, kTwoPi / 2));
  const double tilt = std::acos(std::min(1.0, rng->Uniform(c_min, 1.0)));
  const double dir = rng->Uniform(0, kTwoPi), yaw = rng->Uniform(0, kTwoPi);
  const Eigen::Vector3d axis(std::cos(dir), std::sin(dir), 0);
  return (Eigen::AngleAxisd(tilt, axis) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

Layout MakeLayout(const std::vector<LayoutItem>& items, const LayoutParams& params, Rng* rng) {
  Validate(items, params);
  Layout layout;
  std::vector<int> item_of;  // per instance, in item order
  for (size_t i = 0; i < items.size(); ++i) {
    layout.models.push_back(items[i].model);
    for (int k = 0; k < items[i].count; ++k) item_of.push_back(static_cast<int>(i));
  }
  const size_t n = item_of.size();
  std::vector<Pose> poses;
  std::vector<size_t> order(n);
  size_t failed = 0, placed_most = 0;
  bool ok = false;
  for (int restart = 0; restart <= params.max_restarts && !ok; ++restart) {
    std::iota(order.begin(), order.end(), size_t{0});
    for (size_t i = n; i > 1; --i)  // Fisher-Yates
      std::swap(order[i - 1], order[rng->UniformInt(0, static_cast<int64_t>(i) - 1)]);
    if (params.targets_first) {
      // Targets are placed first: compact packing then puts them in the
      // middle of the cluster, surrounded by the distractors.
      std::stable_partition(order.begin(), order.end(),
                            [&](size_t k) { return items[item_of[k]].role == Role::kTarget; });
    }
    std::vector<const LibraryModel*> models;
    for (size_t k : order) models.push_back(items[item_of[k]].model);
    poses.clear();
    switch (params.kind) {
      case LayoutKind::kTable:
        ok = PlaceTable(models, params, rng, &poses, &failed);
        break;
      case LayoutKind::kPile:
        ok = PlacePile(models, params, rng, &poses, &failed);
        break;
      case LayoutKind::kCanopy:
        ok = PlaceCanopyFruit(models, params, rng, &poses, &failed);
        break;
    }
    placed_most = std::max(placed_most, ok ? n : failed);
  }
  if (!ok) {
    const std::string what = params.kind == LayoutKind::kCanopy ? "half_extent_mm" : "radius_mm";
    const std::string room = params.kind == LayoutKind::kCanopy
                                 ? "the box of half extents " +
                                       Fmt(params.canopy.half_extent_mm.x()) + " x " +
                                       Fmt(params.canopy.half_extent_mm.y()) + " x " +
                                       Fmt(params.canopy.half_extent_mm.z()) + " mm"
                                 : "a disc of radius " + Fmt(params.table.radius_mm) + " mm";
    throw BadInput("", params.field + "." + what,
                   "cannot place " + std::to_string(n) + " objects (" + KindName(params.kind) +
                       " layout) without "
                       "interpenetration in " +
                       room + ": at most " + std::to_string(placed_most) + " fitted in " +
                       std::to_string(params.max_restarts + 1) +
                       " tries; enlarge it or place fewer objects");
  }
  layout.objects.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const size_t inst = order[k];
    const LayoutItem& item = items[item_of[inst]];
    PlacedObject& o = layout.objects[inst];
    o.model = item_of[inst];
    o.role = item.role;
    o.annotated = true;
    o.R_m2w = poses[k].R;
    o.t_m2w = poses[k].t;
    o.mvee_w = TransformEllipsoid(item.model->mvee, o.R_m2w, o.t_m2w);
  }
  if (params.kind == LayoutKind::kCanopy) {
    RedrawOccluders(params, rng, &layout);
  } else if (params.ground_plane) {
    layout.statics.push_back(GroundPlane(params));
  }
  return layout;
}

void RedrawOccluders(const LayoutParams& params, Rng* rng, Layout* layout) {
  if (params.kind != LayoutKind::kCanopy) return;
  std::vector<PlacedObject> kept;
  for (const PlacedObject& o : layout->objects)
    if (o.role != Role::kOccluder) kept.push_back(o);
  layout->objects = kept;
  if (params.canopy.leaves == 0) return;
  Require(params.canopy.leaf != nullptr, params, "leaf", "a leaf model when leaves > 0");
  std::vector<Ellipsoid> fruit;
  for (const PlacedObject& o : kept) fruit.push_back(o.mvee_w);
  std::vector<Pose> poses;
  size_t failed = 0, placed_most = 0;
  bool ok = false;
  for (int restart = 0; restart <= params.max_restarts && !ok; ++restart) {
    poses.clear();
    ok = PlaceLeaves(fruit, params, rng, &poses, &failed);
    placed_most = std::max(placed_most, ok ? poses.size() : failed);
  }
  if (!ok) {
    throw BadInput("", params.field + ".leaves",
                   "cannot place " + std::to_string(params.canopy.leaves) +
                       " leaves clear of the fruit and of each other: at most " +
                       std::to_string(placed_most) + " fitted in " +
                       std::to_string(params.max_restarts + 1) +
                       " tries; place fewer leaves, enlarge half_extent_mm or "
                       "leaf_margin_mm, or set leaves_separate false");
  }
  const int leaf = LeafIndex(layout, params.canopy.leaf);
  for (const Pose& p : poses) {
    PlacedObject o;
    o.model = leaf;
    o.role = Role::kOccluder;
    o.annotated = false;
    o.R_m2w = p.R;
    o.t_m2w = p.t;
    o.mvee_w = TransformEllipsoid(params.canopy.leaf->mvee, p.R, p.t);
    layout->objects.push_back(o);
  }
}

std::vector<Ellipsoid> AnnotatedMvees(const Layout& layout) {
  std::vector<Ellipsoid> out;
  for (const PlacedObject& o : layout.objects)
    if (o.annotated) out.push_back(o.mvee_w);
  return out;
}

Eigen::Vector3d ClusterCentre(const Layout& layout) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const Ellipsoid& e : AnnotatedMvees(layout)) {
    // Half extent along axis k: sqrt(A_kk), A the shape matrix.
    const Eigen::Vector3d half = e.ShapeMatrix().diagonal().cwiseSqrt();
    lo = lo.cwiseMin(e.center - half);
    hi = hi.cwiseMax(e.center + half);
  }
  if (!lo.allFinite()) return Eigen::Vector3d::Zero();
  return 0.5 * (lo + hi);
}

}  // namespace occ
