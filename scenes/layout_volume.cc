// The pile and canopy layouts: objects in any orientation, MVEEs disjoint.
#include <algorithm>
#include <cmath>

#include "scenes/collision.h"
#include "scenes/layout_kinds.h"

namespace occ {
namespace {

constexpr double kTwoPi = 6.283185307179586;

bool OverlapsAny(const Ellipsoid& e, const std::vector<Ellipsoid>& placed, double margin) {
  for (const Ellipsoid& p : placed)
    if (EllipsoidsOverlap(e, p, margin)) return true;
  return false;
}

Eigen::Vector3d InBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& half, Rng* rng) {
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) p[k] = centre[k] + half[k] * rng->Uniform(-1, 1);
  return p;
}

// Whether any triangle of the model under (R, t) meets the ellipsoid.
bool MeshMeets(const LibraryModel& m, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
               const Ellipsoid& e, std::vector<Eigen::Vector3d>* world) {
  if (world->empty())
    for (const Eigen::Vector3d& v : m.mesh.positions) world->push_back(R * v + t);
  const std::vector<Eigen::Vector3d>& w = *world;
  for (const Eigen::Vector3i& tri : m.mesh.triangles)
    if (TriangleMeetsEllipsoid(e, w[tri[0]], w[tri[1]], w[tri[2]])) return true;
  return false;
}

// One drop: orientation and point drawn, the object falls from above the
// pile until its MVEE would meet a placed one, or its lowest vertex the
// plane. Returns the pose and its MVEE (heights are of the MVEE centre).
Pose Drop(const LibraryModel& m, const std::vector<Ellipsoid>& placed, const LayoutParams& params,
          Rng* rng, Ellipsoid* mvee) {
  const Eigen::Matrix3d R = RandomRotation(rng);
  const double a = rng->Uniform(0, kTwoPi);
  const double rad = params.pile.radius_mm * std::sqrt(rng->Uniform());
  const double x = rad * std::cos(a), y = rad * std::sin(a);
  const Eigen::Vector3d Rc = R * m.mvee.center;
  double lowest = INFINITY;
  for (const Eigen::Vector3d& h : m.hull) lowest = std::min(lowest, (R * h).z());
  const double z_floor = Rc.z() - lowest;  // the lowest vertex at z = 0
  auto at = [&](double z) { return TransformEllipsoid(m.mvee, R, Eigen::Vector3d(x, y, z) - Rc); };
  auto collides = [&](double z) { return OverlapsAny(at(z), placed, params.margin); };
  // Start above every placed object's bounding sphere, then fall.
  double z_free = z_floor;
  for (const Ellipsoid& e : placed)
    z_free = std::max(z_free, e.center.z() + e.axes.maxCoeff() + m.mvee.axes.maxCoeff() + 1);
  const double step = std::max(0.05, 0.25 * m.mvee.axes.minCoeff());
  const double grow = 1 + params.margin, r = m.mvee.axes.maxCoeff();
  double z_hit = -INFINITY;
  while (z_free > z_floor) {
    // Far from everything, fall by the bounding spheres' clearance.
    double clear = INFINITY;
    const Eigen::Vector3d c(x, y, z_free);
    for (const Ellipsoid& e : placed)
      clear = std::min(clear, (c - e.center).norm() - grow * (r + e.axes.maxCoeff()) - 1e-9);
    const double z = std::max(z_floor, z_free - std::max(step, clear));
    if (collides(z)) {
      z_hit = z;
      break;
    }
    z_free = z;
  }
  if (std::isfinite(z_hit)) {
    for (int it = 0; it < 60 && z_free - z_hit > 1e-6; ++it) {
      const double mid = 0.5 * (z_free + z_hit);
      (collides(mid) ? z_hit : z_free) = mid;
    }
  }
  *mvee = at(z_free);
  return {R, Eigen::Vector3d(x, y, z_free) - Rc};
}

// The pose of m that rotates it by R and puts its MVEE centre at `centre`;
// *mvee its MVEE there.
Pose CentredPose(const LibraryModel& m, const Eigen::Vector3d& centre, const Eigen::Matrix3d& R,
                 Ellipsoid* mvee) {
  const Eigen::Vector3d t = centre - R * m.mvee.center;
  *mvee = TransformEllipsoid(m.mvee, R, t);
  return {R, t};
}

// Places items 0 .. n-1 in turn, each by up to max_attempts calls of
// place(i), true when that attempt placed it. False, with *failed the item,
// at the first item that no attempt placed.
template <typename Place>
bool PlaceEach(size_t n, int max_attempts, size_t* failed, Place place) {
  for (size_t i = 0; i < n; ++i) {
    bool done = false;
    for (int attempt = 0; attempt < max_attempts && !done; ++attempt) done = place(i);
    if (!done) {
      *failed = i;
      return false;
    }
  }
  return true;
}

}  // namespace

bool PlacePile(const std::vector<const LibraryModel*>& models, const LayoutParams& params, Rng* rng,
               std::vector<Pose>* poses, size_t* /*failed: a pile always grows*/) {
  std::vector<Ellipsoid> placed;
  for (const LibraryModel* m : models) {
    Pose best;
    Ellipsoid best_e;
    for (int c = 0; c < std::max(1, params.pile.candidates); ++c) {
      Ellipsoid e;
      const Pose pose = Drop(*m, placed, params, rng, &e);
      if (c == 0 || e.center.z() < best_e.center.z()) {
        best = pose;
        best_e = e;
      }
    }
    poses->push_back(best);
    placed.push_back(best_e);
  }
  return true;
}

bool PlaceCanopyFruit(const std::vector<const LibraryModel*>& models, const LayoutParams& params,
                      Rng* rng, std::vector<Pose>* poses, size_t* failed) {
  const CanopyParams& c = params.canopy;
  std::vector<Ellipsoid> placed;
  return PlaceEach(models.size(), params.max_attempts, failed, [&](size_t i) {
    const LibraryModel& m = *models[i];
    const Eigen::Vector3d centre = InBox(c.center, c.half_extent_mm, rng);
    Ellipsoid e;
    const Pose pose = CentredPose(m, centre, RandomTiltedRotation(c.max_tilt_rad, rng), &e);
    if (OverlapsAny(e, placed, params.margin)) return false;
    poses->push_back(pose);
    placed.push_back(e);
    return true;
  });
}

bool PlaceLeaves(const std::vector<Ellipsoid>& fruit, const LayoutParams& params, Rng* rng,
                 std::vector<Pose>* poses, size_t* failed) {
  const CanopyParams& c = params.canopy;
  const LibraryModel& leaf = *c.leaf;
  const double grow = c.leaf_margin_mm < 0 ? leaf.mvee.axes.maxCoeff() : c.leaf_margin_mm;
  const Eigen::Vector3d half = c.half_extent_mm + Eigen::Vector3d::Constant(grow);
  std::vector<Ellipsoid> placed;
  const size_t leaves = static_cast<size_t>(std::max(c.leaves, 0));
  return PlaceEach(leaves, params.max_attempts, failed, [&](size_t) {
    const Eigen::Vector3d centre = InBox(c.center, half, rng);
    Ellipsoid e;
    const Pose pose = CentredPose(leaf, centre, RandomRotation(rng), &e);
    if (c.leaves_separate && OverlapsAny(e, placed, params.margin)) return false;
    std::vector<Eigen::Vector3d> world;  // filled on first need
    for (const Ellipsoid& f : fruit)
      if (EllipsoidsOverlap(e, f, 0) && MeshMeets(leaf, pose.R, pose.t, f, &world)) return false;
    poses->push_back(pose);
    placed.push_back(e);
    return true;
  });
}

}  // namespace occ
