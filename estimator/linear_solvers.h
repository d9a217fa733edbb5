// Closed-form (linear) dual quadrics from conics and from planes.
//
// Conditioning frame. The world (mm, objects ~0.5 m from the cameras) is
// badly scaled for the 10 entries of Q*, so both solvers work in a frame
//   x_w = centre + scale * x_f,   i.e. x_w~ = T x_f~,  T = [scale I  centre]
//                                                          [   0       1  ]
// (homogeneous points). Then P x_w~ = (P T) x_f~, so the frame's cameras are
//   P_f = P T                                   (a point map, applied as is),
// and a plane pi_w is tangent to Q_w iff pi_f = T^T pi_w is tangent to Q_f:
//   pi_w^T Q*_w pi_w = pi_f^T Q*_f pi_f  for all pi_w  =>  Q*_w = T Q*_f T^T.
// The centre of Q*_w is therefore centre + scale * (centre of Q*_f). Using
// [I -centre; 0 1] in P_f (the frame moved to -centre) while mapping back
// with +centre, as public ports of Rubino et al.'s code do, is exact only
// when the frame centre is the origin; tests check the sign on exact conics
// with frame centres far from the object.
//
// 2D preconditioning (conics only): each view's image is moved and scaled
// by H (x' = H x) so that its ellipse is centred at the origin with
// sqrt(a^2 + b^2) = 1; then C*' = H C* H^T and P' = H P (points map).
//
// The conic equations vech(P_f Q*_f P_f^T) = s_i vech(C*_i) (Frobenius
// weights: off-diagonals times sqrt 2) are solved with the scales s_i
// eliminated: for unit u_i = vech(C*_i) / |vech(C*_i)| the best s_i leaves
// the residual (I - u_i u_i^T) vech(P_f Q*_f P_f^T), linear in Q*_f; the
// stacked 6n x 10 system's right singular vector of the smallest singular
// value is Q*_f. Planes give one row pi_f^T Q*_f pi_f = 0 each (pi_f unit).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "geometry/ellipse.h"
#include "geometry/ellipsoid.h"

namespace occ {

using ProjectionMatrix = Eigen::Matrix<double, 3, 4>;

// The reason given when the views leave the quadric undetermined (a
// null space of dimension 2 or more: e.g. every camera at one centre).
inline constexpr char kRankDeficient[] = "views do not determine the quadric (rank deficient)";

struct ConditioningFrame {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double scale = 1;
  Eigen::Matrix4d T() const;  // x_w~ = T x_f~
};

struct LinearQuadric {
  bool ok = false;
  Eigen::Matrix4d Q_star = Eigen::Matrix4d::Zero();  // world frame
  std::string reason;                                // when !ok
  // Smallest over second-smallest singular value (0 for exact data).
  double residual_ratio = 0;
};

// One pass of the conic solver in a given frame.
LinearQuadric DualQuadricFromConics(const std::vector<ProjectionMatrix>& P,
                                    const std::vector<Ellipse>& ellipses,
                                    const ConditioningFrame& frame, bool precondition_2d = true);

// One pass of the plane solver in a given frame (planes in world frame).
LinearQuadric DualQuadricFromPlanes(const std::vector<Eigen::Vector4d>& planes,
                                    const ConditioningFrame& frame);

// Least-squares intersection of the rays through the given pixels (nullopt
// when the rays are parallel); with it, a first frame whose scale is the
// object's size seen in the images (mean sqrt(a b) depth / f).
std::optional<Eigen::Vector3d> TriangulateRays(const std::vector<ProjectionMatrix>& P,
                                               const std::vector<Eigen::Vector2d>& pixels);

// The centre of a dual quadric, Q*(0:3, 3) / Q*(3, 3) (nullopt when
// Q*(3, 3) is 0): defined for any solution, ellipsoid or not.
std::optional<Eigen::Vector3d> DualQuadricCentre(const Eigen::Matrix4d& Q_star);

// Two passes: the first in `first`, the second re-centred on the first
// solution's centre with its mean semi-axis as the scale. The ellipsoid, or
// nullopt with the reason.
std::optional<Ellipsoid> TwoPassConics(const std::vector<ProjectionMatrix>& P,
                                       const std::vector<Ellipse>& ellipses,
                                       const ConditioningFrame& first, std::string* reason);
std::optional<Ellipsoid> TwoPassPlanes(const std::vector<Eigen::Vector4d>& planes,
                                       const ConditioningFrame& first, std::string* reason);

}  // namespace occ
