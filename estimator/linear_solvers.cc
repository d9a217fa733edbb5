#include "estimator/linear_solvers.h"

#include <Eigen/Dense>
#include <cmath>

namespace occ {
namespace {

// The 10 unique entries of a symmetric 4x4, in this order.
constexpr int kPairs[10][2] = {{0, 0}, {0, 1}, {0, 2}, {0, 3}, {1, 1},
                               {1, 2}, {1, 3}, {2, 2}, {2, 3}, {3, 3}};
// The 6 unique entries of a symmetric 3x3, Frobenius-weighted.
constexpr int kPairs3[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

Eigen::Matrix4d FromVech10(const Eigen::Matrix<double, 10, 1>& w) {
  Eigen::Matrix4d Q;
  for (int k = 0; k < 10; ++k) {
    Q(kPairs[k][0], kPairs[k][1]) = w(k);
    Q(kPairs[k][1], kPairs[k][0]) = w(k);
  }
  return Q;
}

Eigen::Matrix<double, 6, 1> Vech6(const Eigen::Matrix3d& X) {
  Eigen::Matrix<double, 6, 1> v;
  const double r2 = std::sqrt(2.0);
  for (int k = 0; k < 6; ++k) {
    v(k) = X(kPairs3[k][0], kPairs3[k][1]) * (k < 3 ? 1.0 : r2);
  }
  return v;
}

// G with Vech6(P Q P^T) = G vech10(Q).
Eigen::Matrix<double, 6, 10> ConicMap(const ProjectionMatrix& P) {
  Eigen::Matrix<double, 6, 10> G;
  const double r2 = std::sqrt(2.0);
  for (int r = 0; r < 6; ++r) {
    const int a = kPairs3[r][0], b = kPairs3[r][1];
    const double w = r < 3 ? 1.0 : r2;
    for (int k = 0; k < 10; ++k) {
      const int i = kPairs[k][0], j = kPairs[k][1];
      const double v = i == j ? P(a, i) * P(b, i) : P(a, i) * P(b, j) + P(a, j) * P(b, i);
      G(r, k) = w * v;
    }
  }
  return G;
}

// Right singular vector of the smallest singular value of A (rows x 10).
LinearQuadric NullVector(const Eigen::MatrixXd& A, const ConditioningFrame& frame) {
  LinearQuadric out;
  if (A.rows() < 9) {
    out.reason = "too few constraints for a quadric";
    return out;
  }
  // QR first: the SVD then works on a 10x10 triangle.
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::Matrix<double, 10, 10> R = qr.matrixQR().topRows(10).triangularView<Eigen::Upper>();
  Eigen::JacobiSVD<Eigen::Matrix<double, 10, 10>> svd(R, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  if (!sv.allFinite() || !(sv(0) > 0)) {
    out.reason = "no finite constraints";
    return out;
  }
  if (sv(8) <= 1e-10 * sv(0)) {
    out.reason = kRankDeficient;
    return out;
  }
  out.residual_ratio = sv(9) / sv(8);
  const Eigen::Matrix<double, 10, 1> w = svd.matrixV().col(9);
  const Eigen::Matrix4d T = frame.T();
  out.Q_star = T * FromVech10(w) * T.transpose();
  out.ok = out.Q_star.allFinite();
  if (!out.ok) out.reason = "non-finite solution";
  return out;
}

std::optional<Ellipsoid> Checked(const LinearQuadric& lq, std::string* reason, const char* what) {
  if (!lq.ok) {
    *reason = lq.reason;
    return std::nullopt;
  }
  std::optional<Ellipsoid> e = EllipsoidFromDualQuadric(lq.Q_star);
  if (!e || !e->axes.allFinite() || !e->center.allFinite()) {
    *reason = std::string(what) + " is not an ellipsoid";
    return std::nullopt;
  }
  return e;
}

}  // namespace

Eigen::Matrix4d ConditioningFrame::T() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() *= scale;
  T.topRightCorner<3, 1>() = centre;
  return T;
}

LinearQuadric DualQuadricFromConics(const std::vector<ProjectionMatrix>& P,
                                    const std::vector<Ellipse>& ellipses,
                                    const ConditioningFrame& frame, bool precondition_2d) {
  const Eigen::Matrix4d T = frame.T();
  Eigen::MatrixXd A(6 * P.size(), 10);
  for (size_t i = 0; i < P.size(); ++i) {
    const Ellipse& e = ellipses[i];
    Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
    if (precondition_2d) {
      const double size = std::sqrt(e.a * e.a + e.b * e.b);
      H << 1 / size, 0, -e.cx / size, 0, 1 / size, -e.cy / size, 0, 0, 1;
    }
    const Eigen::Matrix3d C = H * DualConicFromEllipse(e) * H.transpose();
    ProjectionMatrix Pf = H * P[i] * T;
    Pf /= Pf.norm();
    const Eigen::Matrix<double, 6, 1> u = Vech6(C).normalized();
    const Eigen::Matrix<double, 6, 10> G = ConicMap(Pf);
    A.middleRows<6>(6 * i) = G - u * (u.transpose() * G);
  }
  return NullVector(A, frame);
}

LinearQuadric DualQuadricFromPlanes(const std::vector<Eigen::Vector4d>& planes,
                                    const ConditioningFrame& frame) {
  const Eigen::Matrix4d T = frame.T();
  Eigen::MatrixXd A(planes.size(), 10);
  for (size_t r = 0; r < planes.size(); ++r) {
    const Eigen::Vector4d p = (T.transpose() * planes[r]).normalized();
    for (int k = 0; k < 10; ++k) {
      const int i = kPairs[k][0], j = kPairs[k][1];
      A(r, k) = i == j ? p(i) * p(i) : 2 * p(i) * p(j);
    }
  }
  return NullVector(A, frame);
}

std::optional<Eigen::Vector3d> TriangulateRays(const std::vector<ProjectionMatrix>& P,
                                               const std::vector<Eigen::Vector2d>& pixels) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < P.size(); ++i) {
    // Camera centre o = -A^-1 p4, ray direction A^-1 (u, v, 1).
    const Eigen::PartialPivLU<Eigen::Matrix3d> lu(P[i].leftCols<3>());
    const Eigen::Vector3d o = -lu.solve(P[i].col(3));
    const Eigen::Vector3d d =
        lu.solve(Eigen::Vector3d(pixels[i].x(), pixels[i].y(), 1)).normalized();
    const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - d * d.transpose();
    M += proj;
    b += proj * o;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M);
  if (!(eig.eigenvalues()(0) > 1e-9 * eig.eigenvalues()(2))) {
    return std::nullopt;
  }
  const Eigen::Vector3d x = M.ldlt().solve(b);
  if (!x.allFinite()) return std::nullopt;
  return x;
}

std::optional<Eigen::Vector3d> DualQuadricCentre(const Eigen::Matrix4d& Q) {
  if (!(std::abs(Q(3, 3)) > 1e-300)) return std::nullopt;
  const Eigen::Vector3d c = Q.topRightCorner<3, 1>() / Q(3, 3);
  if (!c.allFinite()) return std::nullopt;
  return c;
}

namespace {

// The frame of the second pass: centre of the first solution, its mean
// semi-axis (or the first frame's scale when it is no ellipsoid).
std::optional<ConditioningFrame> SecondFrame(const LinearQuadric& first,
                                             const ConditioningFrame& f0) {
  if (!first.ok) return std::nullopt;
  const std::optional<Eigen::Vector3d> c = DualQuadricCentre(first.Q_star);
  if (!c) return std::nullopt;
  ConditioningFrame f;
  f.centre = *c;
  f.scale = f0.scale;
  if (std::optional<Ellipsoid> e = EllipsoidFromDualQuadric(first.Q_star)) {
    const double m = e->axes.mean();
    if (std::isfinite(m) && m > 0) f.scale = m;
  }
  return f;
}

}  // namespace

std::optional<Ellipsoid> TwoPassConics(const std::vector<ProjectionMatrix>& P,
                                       const std::vector<Ellipse>& ellipses,
                                       const ConditioningFrame& first, std::string* reason) {
  const LinearQuadric pass1 = DualQuadricFromConics(P, ellipses, first);
  const std::optional<ConditioningFrame> f2 = SecondFrame(pass1, first);
  if (!f2) return Checked(pass1, reason, "the closed-form solution");
  return Checked(DualQuadricFromConics(P, ellipses, *f2), reason, "the closed-form solution");
}

std::optional<Ellipsoid> TwoPassPlanes(const std::vector<Eigen::Vector4d>& planes,
                                       const ConditioningFrame& first, std::string* reason) {
  const LinearQuadric pass1 = DualQuadricFromPlanes(planes, first);
  const std::optional<ConditioningFrame> f2 = SecondFrame(pass1, first);
  if (!f2) return Checked(pass1, reason, "the linear box solution");
  return Checked(DualQuadricFromPlanes(planes, *f2), reason, "the linear box solution");
}

}  // namespace occ
