#include "geometry/projection.h"

#include <Eigen/Dense>
#include <cmath>

namespace occ {

Eigen::Matrix<double, 3, 4> Camera::P() const {
  Eigen::Matrix<double, 3, 4> Rt;
  Rt.leftCols<3>() = R_w2c;
  Rt.col(3) = t_w2c;
  return K * Rt;
}

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& x_w) const {
  const Eigen::Vector3d p = K * ToCamera(x_w);
  return p.head<2>() / p.z();
}

const char* ToString(ProjectionStatus status) {
  switch (status) {
    case ProjectionStatus::kEllipse:
      return "ellipse";
    case ProjectionStatus::kBehindCamera:
      return "behind the camera";
    case ProjectionStatus::kCrossesPrincipalPlane:
      return "crosses the principal plane";
    case ProjectionStatus::kContainsCamera:
      return "contains the camera centre";
    case ProjectionStatus::kDegenerate:
      return "degenerate projection";
  }
  return "unknown";
}

Eigen::Matrix3d ProjectDualQuadric(const Eigen::Matrix4d& Q_star,
                                   const Eigen::Matrix<double, 3, 4>& P) {
  const Eigen::Matrix3d C = P * Q_star * P.transpose();
  return 0.5 * (C + C.transpose());
}

Projection ProjectEllipsoid(const Ellipsoid& e, const Camera& camera) {
  Projection out;
  // Depth range over the ellipsoid: z_c(x) = r3 . x + t3 is linear, so its
  // extremes are c_z -/+ sqrt(r3^T A r3) with A the shape matrix.
  const Eigen::Vector3d r3 = camera.R_w2c.row(2).transpose();
  const double cz = r3.dot(e.center) + camera.t_w2c.z();
  const Eigen::Vector3d w = e.axes.cwiseProduct(e.R.transpose() * r3);
  const double half = w.norm();
  out.near_depth = cz - half;
  out.far_depth = cz + half;
  if (!std::isfinite(out.near_depth) || !std::isfinite(out.far_depth)) {
    out.status = ProjectionStatus::kDegenerate;
    return out;
  }
  if (!(out.near_depth > 0)) {
    if (out.far_depth < 0) {
      out.status = ProjectionStatus::kBehindCamera;
    } else if (NormalisedRadiusSquared(e, camera.Centre()) <= 1) {
      out.status = ProjectionStatus::kContainsCamera;
    } else {
      out.status = ProjectionStatus::kCrossesPrincipalPlane;
    }
    return out;
  }
  out.ellipse = EllipseFromDualConic(ProjectDualQuadric(DualQuadricFromEllipsoid(e), camera.P()));
  out.status = out.ellipse ? ProjectionStatus::kEllipse : ProjectionStatus::kDegenerate;
  return out;
}

}  // namespace occ
