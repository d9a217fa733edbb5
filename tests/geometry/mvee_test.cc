// MVEE against independent truth: known ellipsoids, analytic cases, affine
// invariance, and a slow plain-Khachiyan reference on the real models.
#include "geometry/mvee.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "scenes/bundled_models.h"
#include "tests/common/random_geometry.h"
#include "util/error.h"

namespace occ {
namespace {

using Points = std::vector<Eigen::Vector3d>;
using test::RandomRotation;
const double kUnitBallVolume = 4.0 / 3.0 * std::acos(-1.0);

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

double MaxRadiusSquared(const Ellipsoid& e, const Points& points) {
  double m = 0;
  for (const Eigen::Vector3d& p : points) {
    m = std::max(m, NormalisedRadiusSquared(e, p));
  }
  return m;
}

// Angle between two axis directions, the sign ignored.
double AxisAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), std::abs(a.dot(b)));
}

// Plain Khachiyan (1996): no hull, no core set, no away steps, all points,
// uniform start, weights moved only towards the worst point. Its own final
// rescale: the ellipsoid (x-c)^T S^-1 (x-c) <= max_i over all points. The
// dual bound gives lower = V * 3^(3/2) sqrt(det S) <= minimum volume.
struct Reference {
  double volume = 0;  // of its (rescaled, containing) ellipsoid
  double lower = 0;   // certified lower bound on the minimum volume
};

Reference PlainKhachiyan(const Points& raw, double gap_tol) {
  const int n = static_cast<int>(raw.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : raw) mean += p / n;
  double scale = 0;
  for (const Eigen::Vector3d& p : raw) scale = std::max(scale, (p - mean).norm());
  Eigen::Matrix4Xd q(4, n);
  for (int i = 0; i < n; ++i) q.col(i) << (raw[i] - mean) / scale, 1.0;
  Eigen::VectorXd u = Eigen::VectorXd::Constant(n, 1.0 / n);
  Eigen::Matrix4d m_inv;
  Eigen::VectorXd omega(n);
  for (int it = 0;; ++it) {
    if (it % 1000 == 0) {  // rebuild from the weights, against drift
      m_inv = (q * u.asDiagonal() * q.transpose()).inverse();
      omega = (m_inv * q).cwiseProduct(q).colwise().sum().transpose();
    }
    int j;
    const double w = omega.maxCoeff(&j);
    if (std::pow((w - 1) / 3, 1.5) - 1 <= gap_tol || it > 2000000) break;
    const double beta = (w - 4) / (4 * (w - 1));
    u *= 1 - beta;
    u(j) += beta;
    // M <- (1 - beta) M + beta q_j q_j^T (Sherman-Morrison), and omega with it.
    const Eigen::Vector4d g = m_inv * q.col(j);
    const double k = beta / (1 - beta + beta * w);
    m_inv = (m_inv - k * g * g.transpose()) / (1 - beta);
    omega = (omega - k * (q.transpose() * g).cwiseAbs2()) / (1 - beta);
  }
  const Eigen::Matrix3Xd x = q.topRows<3>();
  const Eigen::Vector3d c = x * u;
  const Eigen::Matrix3d s = x * u.asDiagonal() * x.transpose() - c * c.transpose();
  const Eigen::Matrix3d s_inv = s.inverse();
  double r2 = 0;
  for (int i = 0; i < n; ++i) {
    r2 = std::max(r2, (x.col(i) - c).dot(s_inv * (x.col(i) - c)));
  }
  const double unit = kUnitBallVolume * std::pow(scale, 3) * std::sqrt(s.determinant());
  return {unit * std::pow(r2, 1.5), unit * std::pow(3.0, 1.5)};
}

// Points on (and some inside) a random ellipsoid, with the six axis tips:
// with weight 1/6 each they meet John's conditions, so the ellipsoid is the
// MVEE exactly.
Points SampleEllipsoid(const Ellipsoid& e, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> inner(0, 0.95);
  Points s;
  for (int k = 0; k < 3; ++k) {
    s.push_back(Eigen::Vector3d::Unit(k));
    s.push_back(-Eigen::Vector3d::Unit(k));
  }
  for (int i = 0; i < 400; ++i) s.push_back(RandomUnit(rng));
  for (int i = 0; i < 100; ++i) s.push_back(inner(rng) * RandomUnit(rng));
  std::shuffle(s.begin(), s.end(), rng);
  Points out;
  for (const Eigen::Vector3d& v : s) {
    out.push_back(e.center + e.R * e.axes.cwiseProduct(v));
  }
  return out;
}

void ExpectRecovers(const Ellipsoid& truth, const Points& points) {
  MveeOptions tight;
  tight.volume_tol = 1e-10;
  const Ellipsoid e = ComputeMvee(points, tight).ellipsoid;
  EXPECT_TRUE(IsCanonical(e));
  // Centre offset in the truth's own normalised coordinates.
  EXPECT_LE(std::sqrt(NormalisedRadiusSquared(truth, e.center)), 1e-5);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(e.axes(k) / truth.axes(k), 1, 1e-5) << "axis " << k;
    EXPECT_LE(AxisAngle(e.R.col(k), truth.R.col(k)), 1e-5) << "axis " << k;
  }
  EXPECT_LE(MaxRadiusSquared(e, points), 1.0);
  // The default tolerance still gets the volume to 1e-5.
  const MveeResult r = ComputeMvee(points);
  EXPECT_LE(r.ellipsoid.volume(), truth.volume() * (1 + 1e-5));
  EXPECT_GE(r.ellipsoid.volume(), truth.volume() * (1 - 1e-12));
  // The reported gap is an honest bound against the true minimum, up to the
  // rounding of the sample points (relative to the smallest axis).
  const double rounding = 1e-15 * (truth.center.norm() + truth.axes(0)) / truth.axes(2);
  EXPECT_LE(r.ellipsoid.volume() / truth.volume() - 1, r.volume_gap + 1e-12 + 3 * rounding);
  EXPECT_LE(MaxRadiusSquared(r.ellipsoid, points), 1.0);
}

TEST(Mvee, RecoversRandomEllipsoidsFromSurfaceSamples) {
  std::mt19937_64 rng(20240601);
  std::uniform_real_distribution<double> pos(-100, 100), len(5, 80);
  for (int trial = 0; trial < 5; ++trial) {
    Ellipsoid truth;
    truth.center = Eigen::Vector3d(pos(rng), pos(rng), pos(rng));
    Eigen::Vector3d axes(len(rng), len(rng), len(rng));
    std::sort(axes.data(), axes.data() + 3, std::greater<double>());
    axes(1) = std::min(axes(1), 0.9 * axes(0));  // distinct, so R is defined
    axes(2) = std::min(axes(2), 0.9 * axes(1));
    truth.axes = axes;
    truth.R = RandomRotation(rng);
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectRecovers(truth, SampleEllipsoid(truth, rng));
  }
}

TEST(Mvee, RecoversThinEllipsoids) {
  std::mt19937_64 rng(7);
  for (double thin : {1e-4, 5e-6}) {  // relative thickness 2e-6 and 1e-7
    Ellipsoid truth;
    truth.center = Eigen::Vector3d(1000, -20, 3);
    truth.axes = Eigen::Vector3d(50, 30, thin);
    truth.R = RandomRotation(rng);
    SCOPED_TRACE("thin axis " + std::to_string(thin));
    ExpectRecovers(truth, SampleEllipsoid(truth, rng));
  }
}

TEST(Mvee, CubeCornersGiveTheCircumscribedSphere) {
  Points cube;
  for (int i = 0; i < 8; ++i) {
    cube.emplace_back(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  }
  Points with_inner = cube;  // face centres and the centre change nothing
  for (int k = 0; k < 3; ++k) {
    with_inner.push_back(Eigen::Vector3d::Unit(k));
    with_inner.push_back(-Eigen::Vector3d::Unit(k));
  }
  with_inner.push_back(Eigen::Vector3d::Zero());
  for (const Points& points : {cube, with_inner}) {
    const MveeResult r = ComputeMvee(points);
    EXPECT_EQ(ConvexHullVertices(points).size(), 8u);
    EXPECT_LE(r.ellipsoid.center.norm(), 1e-9);
    EXPECT_LE((r.ellipsoid.ShapeMatrix() - 3 * Eigen::Matrix3d::Identity()).norm(), 3e-5);
    EXPECT_NEAR(r.ellipsoid.volume(), kUnitBallVolume * std::pow(3, 1.5),
                1e-5 * r.ellipsoid.volume());
    EXPECT_LE(MaxRadiusSquared(r.ellipsoid, points), 1.0);
  }
}

TEST(Mvee, RegularTetrahedronAndItsAffineImages) {
  // Regular tetrahedron with circumradius sqrt(3) about the origin; its MVEE
  // is the circumscribed ball, and that of any tetrahedron A t + b is the
  // image of the ball: centre b, shape 3 A A^T.
  const Points regular = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> entry(-2, 2);
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    if (trial > 0) {
      do {
        for (int i = 0; i < 9; ++i) a(i) = entry(rng);
      } while (std::abs(a.determinant()) < 0.5);
      b = Eigen::Vector3d(entry(rng), entry(rng), entry(rng)) * 50;
    }
    Points points;
    for (const Eigen::Vector3d& t : regular) points.push_back(a * t + b);
    const MveeResult r = ComputeMvee(points);
    const Eigen::Matrix3d shape = 3 * a * a.transpose();
    EXPECT_LE((r.ellipsoid.center - b).norm(), 1e-6 * std::sqrt(shape.norm()));
    EXPECT_LE((r.ellipsoid.ShapeMatrix() - shape).norm(), 1e-5 * shape.norm());
    const double volume = kUnitBallVolume * std::pow(3, 1.5) * std::abs(a.determinant());
    EXPECT_NEAR(r.ellipsoid.volume() / volume, 1, 1e-5);
    EXPECT_LE(MaxRadiusSquared(r.ellipsoid, points), 1.0);
  }
}

TEST(Mvee, CommutesWithAffineMaps) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0, 1);
  Points points(300);
  for (Eigen::Vector3d& p : points) p = Eigen::Vector3d(n(rng), n(rng), n(rng));
  const Eigen::Matrix3d a =
      RandomRotation(rng) * Eigen::Vector3d(7, 1.5, 0.3).asDiagonal() * RandomRotation(rng);
  const Eigen::Vector3d b(250, -40, 12);
  Points mapped;
  for (const Eigen::Vector3d& p : points) mapped.push_back(a * p + b);
  MveeOptions tight;
  tight.volume_tol = 1e-10;
  const Ellipsoid e = ComputeMvee(points, tight).ellipsoid;
  const Ellipsoid f = ComputeMvee(mapped, tight).ellipsoid;
  const Eigen::Matrix3d shape = a * e.ShapeMatrix() * a.transpose();
  EXPECT_LE((f.center - (a * e.center + b)).norm(), 1e-6 * f.axes(0));
  EXPECT_LE((f.ShapeMatrix() - shape).norm(), 1e-6 * shape.norm());
  // Default tolerance: volumes scale by |det A|.
  const double v = ComputeMvee(points).ellipsoid.volume();
  const double w = ComputeMvee(mapped).ellipsoid.volume();
  EXPECT_NEAR(w / (std::abs(a.determinant()) * v), 1, 2e-5);
}

TEST(Mvee, DeterministicAndIndependentOfOrder) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  Points points(500);
  for (Eigen::Vector3d& p : points) p = Eigen::Vector3d(u(rng), 2 * u(rng), u(rng));
  const MveeResult a = ComputeMvee(points), b = ComputeMvee(points);
  EXPECT_EQ(a.ellipsoid.center, b.ellipsoid.center);
  EXPECT_EQ(a.ellipsoid.axes, b.ellipsoid.axes);
  EXPECT_EQ(a.ellipsoid.R, b.ellipsoid.R);
  std::shuffle(points.begin(), points.end(), rng);
  const MveeResult c = ComputeMvee(points);
  EXPECT_NEAR(c.ellipsoid.volume() / a.ellipsoid.volume(), 1, 2e-5);
}

TEST(ConvexHull, VerticesOfPointsOnAnEllipsoidWithInteriorAndDuplicates) {
  // Every point of a strictly convex surface is a hull vertex; interior
  // points and later duplicates are not. Affine maps keep that.
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> inner(0, 0.9);
  std::uniform_int_distribution<int> kind(0, 3);
  const Eigen::Matrix3d a =
      RandomRotation(rng) * Eigen::Vector3d(300, 20, 1).asDiagonal() * RandomRotation(rng);
  const Eigen::Vector3d b(1e5, -2e4, 7e3);
  Points points;
  std::vector<int> expected;
  for (int i = 0; i < 3000; ++i) {
    const int k = kind(rng);
    if (k == 0 && !expected.empty()) {  // duplicate of an earlier vertex
      points.push_back(points[expected[i % expected.size()]]);
      continue;
    }
    const Eigen::Vector3d v = RandomUnit(rng) * (k == 1 ? inner(rng) : 1.0);
    if (k != 1) expected.push_back(i);
    points.push_back(a * v + b);
  }
  EXPECT_EQ(ConvexHullVertices(points), expected);
}

void ExpectBadInput(const Points& points) {
  for (int call = 0; call < 2; ++call) {
    try {
      if (call == 0)
        ConvexHullVertices(points);
      else
        ComputeMvee(points);
      ADD_FAILURE() << "no error for " << points.size() << " points";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput) << e.what();
      EXPECT_EQ(e.field(), "vertices");
      EXPECT_FALSE(e.message().empty());
    }
  }
}

TEST(Mvee, DegenerateInputIsBadInput) {
  ExpectBadInput({});
  ExpectBadInput({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-10, 10);
  const Eigen::Vector3d origin(3, -7, 100), e1 = RandomUnit(rng);
  const Eigen::Vector3d e2 = e1.cross(RandomUnit(rng)).normalized();
  Points plane, line, thin;
  for (int i = 0; i < 10; ++i) {
    plane.push_back(origin + u(rng) * e1 + u(rng) * e2);  // coplanar to rounding
    line.push_back(origin + u(rng) * e1);
  }
  ExpectBadInput(plane);
  ExpectBadInput(line);
  thin = plane;  // relative thickness 1e-13: flat for all purposes
  thin.push_back(origin + 1e-12 * e1.cross(e2));
  ExpectBadInput(thin);
  Points three;
  for (int i = 0; i < 4; ++i) three.insert(three.end(), {{0, 0, 0}, {1, 2, 3}, {-1, 5, 2}});
  ExpectBadInput(three);
  Points cube;
  for (int i = 0; i < 8; ++i) cube.emplace_back(i & 1, i & 2, i & 4);
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Points p = cube;
    p[5].y() = bad;
    ExpectBadInput(p);
  }
}

TEST(Mvee, BadOptions) {
  Points cube;
  for (int i = 0; i < 8; ++i) cube.emplace_back(i & 1, i & 2, i & 4);
  for (double tol : {0.0, -1.0, 2.0, std::numeric_limits<double>::quiet_NaN()}) {
    MveeOptions o;
    o.volume_tol = tol;
    try {
      ComputeMvee(cube, o);
      ADD_FAILURE() << "no error for volume_tol " << tol;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kBadInput);
      EXPECT_EQ(e.field(), "volume_tol");
    }
  }
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  Points random(100);
  for (Eigen::Vector3d& p : random) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  MveeOptions o;
  o.max_iterations = 0;  // the core set alone is not the MVEE
  try {
    ComputeMvee(random, o);
    ADD_FAILURE() << "no error with max_iterations 0";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kFailure);
  }
}

// Many points on the surface of a box (a grid on each face) and inside it:
// the MVEE is that of the eight corners, the box's affine image of the cube's
// circumscribed sphere: semi-axes sqrt(3) times the half sides, the box's
// centre and axes. Only the corners can carry weight, so the working set
// must find them among thousands of points that tie or nearly tie.
TEST(Mvee, BoxSurfaceGridGivesTheCornersEllipsoid) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d half(40, 25, 6);
  const Eigen::Matrix3d rot = RandomRotation(rng);
  const Eigen::Vector3d centre(-300, 120, 45);
  Points points;
  const int g = 24;
  for (int axis = 0; axis < 3; ++axis) {
    for (double side : {-1.0, 1.0}) {
      for (int i = 0; i <= g; ++i) {
        for (int j = 0; j <= g; ++j) {
          Eigen::Vector3d v;
          v(axis) = side;
          v((axis + 1) % 3) = -1 + 2.0 * i / g;
          v((axis + 2) % 3) = -1 + 2.0 * j / g;
          points.push_back(centre + rot * half.cwiseProduct(v));
        }
      }
    }
  }
  for (int i = 0; i < 5000; ++i) {
    points.push_back(centre + rot * half.cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng))));
  }
  std::shuffle(points.begin(), points.end(), rng);
  Ellipsoid truth;
  truth.center = centre;
  truth.axes = std::sqrt(3.0) * half;
  truth.R = rot;
  truth = Canonical(truth);
  const MveeResult r = ComputeMvee(points);
  EXPECT_LE(MaxRadiusSquared(r.ellipsoid, points), 1.0);
  EXPECT_LE(r.ellipsoid.volume(), truth.volume() * (1 + 1e-5));
  EXPECT_GE(r.ellipsoid.volume(), truth.volume() * (1 - 1e-9));
  EXPECT_LE(std::sqrt(NormalisedRadiusSquared(truth, r.ellipsoid.center)), 1e-4);
  EXPECT_LE((r.ellipsoid.ShapeMatrix() - truth.ShapeMatrix()).norm(),
            1e-4 * truth.ShapeMatrix().norm());
  EXPECT_LT(r.working_set, static_cast<int>(points.size()));
}

// A tetrahedron's vertices, points on its faces and edges, and points
// inside: the MVEE is the affine image of the regular tetrahedron's
// circumscribed ball, whatever the other points.
TEST(Mvee, SimplexWithFaceAndInteriorPointsGivesTheVerticesEllipsoid) {
  const Points regular = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> entry(-2, 2);
  std::exponential_distribution<double> ex(1);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::Matrix3d a;
    do {
      for (int i = 0; i < 9; ++i) a(i) = entry(rng);
    } while (std::abs(a.determinant()) < 0.5);
    const Eigen::Vector3d b = Eigen::Vector3d(entry(rng), entry(rng), entry(rng)) * 100;
    Points points;
    for (int i = 0; i < 6000; ++i) {
      // Barycentric weights on 2, 3 or 4 vertices: edges, faces, inside.
      const int on = 2 + i % 3;
      double w[4] = {0, 0, 0, 0}, sum = 0;
      for (int k = 0; k < on; ++k) sum += (w[(i / 3 + k) % 4] = ex(rng));
      Eigen::Vector3d t = Eigen::Vector3d::Zero();
      for (int k = 0; k < 4; ++k) t += w[k] / sum * regular[k];
      points.push_back(a * t + b);
    }
    for (const Eigen::Vector3d& t : regular) points.push_back(a * t + b);
    std::shuffle(points.begin(), points.end(), rng);
    const MveeResult r = ComputeMvee(points);
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Eigen::Matrix3d shape = 3 * a * a.transpose();
    const double volume = kUnitBallVolume * std::pow(3, 1.5) * std::abs(a.determinant());
    EXPECT_LE(MaxRadiusSquared(r.ellipsoid, points), 1.0);
    EXPECT_LE(r.ellipsoid.volume(), volume * (1 + 1e-5));
    EXPECT_GE(r.ellipsoid.volume(), volume * (1 - 1e-9));
    EXPECT_LE((r.ellipsoid.center - b).norm(), 1e-4 * std::sqrt(shape.norm()));
    EXPECT_LE((r.ellipsoid.ShapeMatrix() - shape).norm(), 1e-4 * shape.norm());
  }
}

// A dense sample of an ellipsoid's surface (every point on the boundary of
// the answer, so every one is a candidate until the end) with the six axis
// tips: the ellipsoid itself, at the default and a tight tolerance.
TEST(Mvee, DenseEllipsoidSurfaceSample) {
  std::mt19937_64 rng(29);
  Ellipsoid truth;
  truth.center = Eigen::Vector3d(12, -7, 300);
  truth.axes = Eigen::Vector3d(70, 33, 9);
  truth.R = RandomRotation(rng);
  Points points;
  for (int k = 0; k < 3; ++k) {
    for (double s : {-1.0, 1.0}) {
      points.push_back(truth.center + truth.R * (s * truth.axes(k) * Eigen::Vector3d::Unit(k)));
    }
  }
  for (int i = 0; i < 30000; ++i) {
    points.push_back(truth.center + truth.R * truth.axes.cwiseProduct(RandomUnit(rng)));
  }
  std::shuffle(points.begin(), points.end(), rng);
  for (double tol : {1e-5, 1e-10}) {
    MveeOptions o;
    o.volume_tol = tol;
    const MveeResult r = ComputeMvee(points, o);
    SCOPED_TRACE("tol " + std::to_string(tol));
    EXPECT_LE(MaxRadiusSquared(r.ellipsoid, points), 1.0);
    EXPECT_LE(r.ellipsoid.volume(), truth.volume() * (1 + tol + 1e-12));
    EXPECT_GE(r.ellipsoid.volume(), truth.volume() * (1 - 1e-12));
    EXPECT_LE(r.volume_gap, tol);
  }
}

// Random anisotropic clouds of a few thousand points against the slow plain
// Khachiyan run on every point.
TEST(Mvee, RandomCloudsMatchPlainKhachiyan) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n(0, 1);
  std::student_t_distribution<double> heavy(3);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Matrix3d a =
        RandomRotation(rng) * Eigen::Vector3d(50, 10, 2).asDiagonal() * RandomRotation(rng);
    Points points(1500);
    for (Eigen::Vector3d& p : points) {
      p = trial == 0 ? Eigen::Vector3d(n(rng), n(rng), n(rng))
                     : Eigen::Vector3d(heavy(rng), heavy(rng), heavy(rng));
      p = a * p + Eigen::Vector3d(5, 6, 7);
    }
    SCOPED_TRACE("trial " + std::to_string(trial));
    const MveeResult r = ComputeMvee(points);
    EXPECT_LE(MaxRadiusSquared(r.ellipsoid, points), 1.0);
    const Reference ref = PlainKhachiyan(points, 2e-5);
    const double v = r.ellipsoid.volume();
    EXPECT_GE(v, ref.lower * (1 - 1e-12));
    EXPECT_LE(v, ref.volume * (1 + 1e-5));
    EXPECT_GE(v, ref.volume * (1 - 1e-4));
  }
}

// Every bundled model, the four real ones and the procedural cup and fruit
// (all raw vertices: duplicates and interior ones too), as `occbench perf`
// times them.
class MveeModel : public ::testing::TestWithParam<const char*> {};

TEST_P(MveeModel, ContainsEveryVertexAndMatchesPlainKhachiyan) {
  const Points points = LoadBundledModel(GetParam(), OCC_MODELS_DIR).AllVertices();
  ASSERT_GT(points.size(), 500u);
  const MveeResult r = ComputeMvee(points);
  EXPECT_TRUE(IsCanonical(r.ellipsoid));
  EXPECT_GE(r.working_set, 4);
  EXPECT_LE(r.working_set, static_cast<int>(points.size()));
  EXPECT_LE(r.volume_gap, 1e-5);
  for (const Eigen::Vector3d& p : points) {
    ASSERT_LE(NormalisedRadiusSquared(r.ellipsoid, p), 1.0) << p.transpose();
  }
  const Reference ref = PlainKhachiyan(points, 2e-5);
  const double v = r.ellipsoid.volume();
  EXPECT_LE(v, ref.volume * (1 + 1e-4));
  EXPECT_GE(v, ref.volume * (1 - 1e-4));
  EXPECT_GE(v, ref.lower * (1 - 1e-12));  // nothing beats the dual bound
  EXPECT_LE(v, ref.volume * (1 + 1e-5));  // ours is certified to 1e-5
}

INSTANTIATE_TEST_SUITE_P(AssimpModels, MveeModel,
                         ::testing::Values("duck", "spider", "teapot", "wuson", "cup", "fruit"));

}  // namespace
}  // namespace occ
