// Projection of ellipsoids through a pinhole camera (OpenCV convention).
//
// x_c = R_w2c x_w + t_w2c; pixel (u, v) = K x_c / z_c. P = K [R_w2c | t_w2c].
// The image of an ellipsoid is the ellipse of the dual conic C* = P Q* P^T,
// but only when the whole ellipsoid lies in front of the camera (z_c > 0 at
// every point). Otherwise C* may still describe a perfectly valid-looking
// ellipse (a phantom), so the check is made on the ellipsoid itself: its
// nearest extent along the optical axis, c_z - sqrt(e_z^T A e_z), must be
// positive.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "geometry/ellipse.h"
#include "geometry/ellipsoid.h"

namespace occ {

struct Camera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_w2c = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_w2c = Eigen::Vector3d::Zero();

  Eigen::Matrix<double, 3, 4> P() const;
  Eigen::Vector3d ToCamera(const Eigen::Vector3d& x_w) const { return R_w2c * x_w + t_w2c; }
  // Pixel of a point in front of the camera.
  Eigen::Vector2d Project(const Eigen::Vector3d& x_w) const;
  // Camera centre in world coordinates.
  Eigen::Vector3d Centre() const { return -R_w2c.transpose() * t_w2c; }
};

enum class ProjectionStatus {
  kEllipse,                // wholly in front of the camera: a valid ellipse
  kBehindCamera,           // wholly behind the principal plane
  kCrossesPrincipalPlane,  // straddles z_c = 0, camera centre outside
  kContainsCamera,         // the camera centre is inside the ellipsoid
  kDegenerate,             // numerically no ellipse (e.g. projects to a line)
};

const char* ToString(ProjectionStatus status);

struct Projection {
  ProjectionStatus status = ProjectionStatus::kDegenerate;
  std::optional<Ellipse> ellipse;  // set iff status == kEllipse
  double near_depth = 0;           // min z_c over the ellipsoid (mm)
  double far_depth = 0;            // max z_c over the ellipsoid (mm)
};

Projection ProjectEllipsoid(const Ellipsoid& e, const Camera& camera);

// The dual conic P Q* P^T itself, with no visibility check.
Eigen::Matrix3d ProjectDualQuadric(const Eigen::Matrix4d& Q_star,
                                   const Eigen::Matrix<double, 3, 4>& P);

}  // namespace occ
