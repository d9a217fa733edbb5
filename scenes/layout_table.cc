// The table layout: upright objects on z = 0, footprint pieces kept apart.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "scenes/collision.h"
#include "scenes/footprint.h"
#include "scenes/layout_kinds.h"

namespace occ {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// A convex piece of a footprint: its polygon relative to the object's
// position and the bounding circle of the polygon.
struct Piece {
  Polygon poly;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0;
};

// An object's footprint, rotated, relative to its position; in world
// coordinates once placed (Place).
struct Footprint {
  std::vector<Piece> pieces;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0;  // bounding circle of all pieces about centre
};

Footprint Rotated(const std::vector<Polygon>& pieces, const Eigen::Matrix2d& R) {
  Footprint f;
  for (const Polygon& local : pieces) {
    Piece piece;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
    for (const Eigen::Vector2d& p : local) {
      piece.poly.push_back(R * p);
      lo = lo.cwiseMin(piece.poly.back());
      hi = hi.cwiseMax(piece.poly.back());
      f.radius = std::max(f.radius, piece.poly.back().norm());
    }
    piece.centre = 0.5 * (lo + hi);
    for (const Eigen::Vector2d& p : piece.poly)
      piece.radius = std::max(piece.radius, (p - piece.centre).norm());
    f.pieces.push_back(std::move(piece));
  }
  return f;
}

Footprint Place(const Footprint& local, const Eigen::Vector2d& centre) {
  Footprint f = local;
  f.centre = centre;
  for (Piece& piece : f.pieces) {
    piece.centre += centre;
    for (Eigen::Vector2d& p : piece.poly) p += centre;
  }
  return f;
}

bool Collides(const Footprint& f, const std::vector<Footprint>& placed, double gap) {
  for (const Footprint& g : placed) {
    if ((f.centre - g.centre).norm() > f.radius + g.radius + gap) continue;
    for (const Piece& a : f.pieces) {
      for (const Piece& b : g.pieces) {
        if ((a.centre - b.centre).norm() > a.radius + b.radius + gap) continue;
        if (!PolygonsSeparated(a.poly, b.poly, gap)) return true;
      }
    }
  }
  return false;
}

bool InsideDisc(const Footprint& f, double radius) {
  for (const Piece& piece : f.pieces)
    for (const Eigen::Vector2d& p : piece.poly)
      if (p.norm() > radius) return false;
  return true;
}

// Distance the footprint may move before its bounding circle reaches a
// placed one's grown by gap (<= 0: they may touch now).
double Clearance(const Eigen::Vector2d& centre, double r, const std::vector<Footprint>& placed,
                 double gap) {
  double d = INFINITY;
  for (const Footprint& g : placed)
    d = std::min(d, (centre - g.centre).norm() - r - g.radius - gap);
  return d;
}

// Slides the footprint from outside everything along -u towards the origin
// and returns where it first touches (a free position), or the origin.
Eigen::Vector2d Slide(const Footprint& local, const Eigen::Vector2d& u,
                      const std::vector<Footprint>& placed, double gap) {
  const double r = local.radius;
  double s_free = r + gap + 1;
  for (const Footprint& g : placed)
    s_free = std::max(s_free, g.centre.norm() + g.radius + r + gap + 1);
  const double min_step = std::max(0.1, 0.1 * r);
  double s_hit = -1;
  while (true) {
    // Far from everything, jump by the clearance; near, march in small steps.
    const double clear = Clearance(s_free * u, r, placed, gap);
    const double s = std::max(0.0, s_free - std::max(min_step, clear));
    if (Collides(Place(local, s * u), placed, gap)) {
      s_hit = s;
      break;
    }
    s_free = s;
    if (s == 0) return Eigen::Vector2d::Zero();
  }
  for (int it = 0; it < 40 && s_free - s_hit > 1e-3; ++it) {
    const double mid = 0.5 * (s_free + s_hit);
    if (Collides(Place(local, mid * u), placed, gap))
      s_hit = mid;
    else
      s_free = mid;
  }
  return s_free * u;
}

}  // namespace

bool PlaceTable(const std::vector<const LibraryModel*>& models, const LayoutParams& params,
                Rng* rng, std::vector<Pose>* poses, size_t* failed) {
  const TableParams& tp = params.table;
  std::vector<Footprint> placed;
  for (size_t i = 0; i < models.size(); ++i) {
    // Compact: the valid candidate nearest the centre out of tp.candidates;
    // uniform: the first valid one.
    const int wanted = tp.compact ? std::max(1, tp.candidates) : 1;
    int found = 0;
    Pose best;
    Footprint best_f;
    for (int attempt = 0; attempt < params.max_attempts && found < wanted; ++attempt) {
      const double yaw = rng->Uniform(0, kTwoPi);
      const double a = rng->Uniform(0, kTwoPi), b = rng->Uniform();
      Pose pose;
      pose.R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      // Exact: an upright rotation leaves z untouched, the base stays at 0.
      pose.R.row(2) = Eigen::RowVector3d(0, 0, 1);
      pose.R.col(2) = Eigen::Vector3d(0, 0, 1);
      const Eigen::Matrix2d rot = pose.R.topLeftCorner<2, 2>();
      const Footprint local = Rotated(models[i]->footprint, rot);
      const double r = local.radius;
      const Eigen::Vector2d u(std::cos(a), std::sin(a));
      Eigen::Vector2d centre;
      if (tp.compact) {
        centre = Slide(local, u, placed, tp.gap_mm);
      } else {
        if (r > tp.radius_mm) continue;
        centre = std::sqrt(b) * (tp.radius_mm - r) * u;
      }
      const Footprint f = Place(local, centre);
      if (!InsideDisc(f, tp.radius_mm) || Collides(f, placed, tp.gap_mm)) continue;
      pose.t = Eigen::Vector3d(centre.x(), centre.y(), 0);
      if (found == 0 || centre.norm() < best_f.centre.norm()) {
        best = pose;
        best_f = f;
      }
      ++found;
    }
    if (found == 0) {
      *failed = i;
      return false;
    }
    poses->push_back(best);
    placed.push_back(best_f);
  }
  return true;
}

}  // namespace occ
