#include "geometry/ellipsoid.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "geometry/ellipse.h"

namespace occ {

double Ellipsoid::volume() const { return 4.0 / 3.0 * kPi * axes.x() * axes.y() * axes.z(); }

Eigen::Matrix3d Ellipsoid::ShapeMatrix() const {
  return R * axes.cwiseProduct(axes).asDiagonal() * R.transpose();
}

namespace {

// Nearest orthonormal matrix with det +1 (polar factor via SVD).
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  return R;
}

Eigen::Matrix4d Frame(const Ellipsoid& e) {
  Eigen::Matrix4d Z = Eigen::Matrix4d::Identity();
  Z.topLeftCorner<3, 3>() = e.R;
  Z.topRightCorner<3, 1>() = e.center;
  return Z;
}

}  // namespace

Ellipsoid Canonical(const Ellipsoid& e) {
  std::array<int, 3> order = {0, 1, 2};
  std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return e.axes[i] > e.axes[j]; });
  Ellipsoid c;
  c.center = e.center;
  Eigen::Matrix3d R;
  for (int k = 0; k < 3; ++k) {
    c.axes[k] = e.axes[order[k]];
    R.col(k) = e.R.col(order[k]);
  }
  if (R.determinant() < 0) R.col(2) *= -1;
  c.R = NearestRotation(R);
  return c;
}

bool IsCanonical(const Ellipsoid& e, double tol) {
  if (!e.center.allFinite() || !e.axes.allFinite() || !e.R.allFinite()) return false;
  if (!(e.axes.z() > 0) || e.axes.x() < e.axes.y() || e.axes.y() < e.axes.z()) return false;
  const double orth = (e.R.transpose() * e.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orth <= tol && std::abs(e.R.determinant() - 1) <= tol;
}

std::optional<Ellipsoid> EllipsoidFromShape(const Eigen::Vector3d& center,
                                            const Eigen::Matrix3d& A_in) {
  if (!center.allFinite() || !A_in.allFinite()) return std::nullopt;
  const Eigen::Matrix3d A = 0.5 * (A_in + A_in.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
  if (eig.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector3d l = eig.eigenvalues();  // ascending
  if (!(l.minCoeff() > 0) || !(l.maxCoeff() < HUGE_VAL)) return std::nullopt;
  Ellipsoid e;
  e.center = center;
  for (int k = 0; k < 3; ++k) {
    e.axes[k] = std::sqrt(l[2 - k]);
    e.R.col(k) = eig.eigenvectors().col(2 - k);
  }
  return Canonical(e);
}

Eigen::Matrix4d QuadricFromEllipsoid(const Ellipsoid& e) {
  const Eigen::Matrix4d Z_inv = Frame(e).inverse();
  const Eigen::Vector3d inv2 = e.axes.cwiseProduct(e.axes).cwiseInverse();
  return Z_inv.transpose() * Eigen::Vector4d(inv2.x(), inv2.y(), inv2.z(), -1).asDiagonal() * Z_inv;
}

Eigen::Matrix4d DualQuadricFromEllipsoid(const Ellipsoid& e) {
  const Eigen::Matrix4d Z = Frame(e);
  const Eigen::Vector3d a2 = e.axes.cwiseProduct(e.axes);
  return Z * Eigen::Vector4d(a2.x(), a2.y(), a2.z(), -1).asDiagonal() * Z.transpose();
}

std::optional<Ellipsoid> EllipsoidFromDualQuadric(const Eigen::Matrix4d& Q_in) {
  if (!Q_in.allFinite()) return std::nullopt;
  const Eigen::Matrix4d Q = 0.5 * (Q_in + Q_in.transpose());
  // Q* = k [A - c c^T, -c; -c^T, -1]: Q(3,3) = -k.
  const double k = -Q(3, 3);
  const double norm = Q.cwiseAbs().maxCoeff();
  if (!(norm > 0) || std::abs(k) <= 1e-14 * norm) return std::nullopt;
  const Eigen::Matrix4d N = Q / k;
  const Eigen::Vector3d c = -N.topRightCorner<3, 1>();
  const Eigen::Matrix3d A = N.topLeftCorner<3, 3>() + c * c.transpose();
  return EllipsoidFromShape(c, A);
}

std::optional<Ellipsoid> EllipsoidFromQuadric(const Eigen::Matrix4d& Q_in) {
  if (!Q_in.allFinite()) return std::nullopt;
  const Eigen::Matrix4d Q = 0.5 * (Q_in + Q_in.transpose());
  const Eigen::Matrix3d B = Q.topLeftCorner<3, 3>();
  Eigen::LDLT<Eigen::Matrix3d> ldlt(B);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector3d c = -ldlt.solve(Q.topRightCorner<3, 1>());
  if (!c.allFinite()) return std::nullopt;
  // Q = k [A^-1, -A^-1 c; ., c^T A^-1 c - 1]: k = c^T B c - Q33.
  const double k = c.dot(B * c) - Q(3, 3);
  if (!(std::abs(k) > 0)) return std::nullopt;
  const Eigen::Matrix3d A_inv = B / k;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A_inv);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0)) return std::nullopt;
  const Eigen::Matrix3d A = eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                            eig.eigenvectors().transpose();
  return EllipsoidFromShape(c, A);
}

double NormalisedRadiusSquared(const Ellipsoid& e, const Eigen::Vector3d& x) {
  const Eigen::Vector3d y = (e.R.transpose() * (x - e.center)).cwiseQuotient(e.axes);
  return y.squaredNorm();
}

double MajorAxisAngle(const Ellipsoid& a, const Ellipsoid& b) {
  const Eigen::Vector3d u = a.R.col(0).normalized();
  const Eigen::Vector3d v = b.R.col(0).normalized();
  // atan2(|u x v|, |u . v|) is accurate at both ends, unlike acos.
  return std::atan2(u.cross(v).norm(), std::abs(u.dot(v)));
}

}  // namespace occ
