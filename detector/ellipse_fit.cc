#include "detector/ellipse_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "geometry/mvee2d.h"

namespace occ {
namespace {

using Params = Eigen::Matrix<double, 5, 1>;

Ellipse FromParams(const Params& p) { return {p[0], p[1], std::exp(p[2]), std::exp(p[3]), p[4]}; }

// RadialDistance with the ellipse's trigonometry done once.
struct Radial {
  explicit Radial(const Ellipse& e)
      : cx(e.cx),
        cy(e.cy),
        ia(1 / e.a),
        ib(1 / e.b),
        c(std::cos(e.theta)),
        s(std::sin(e.theta)),
        minab(std::min(e.a, e.b)) {}
  double operator()(const Eigen::Vector2d& p) const {
    const double dx = p.x() - cx, dy = p.y() - cy;
    const double y1 = c * dx + s * dy, y2 = -s * dx + c * dy;
    const double len2 = y1 * y1 + y2 * y2;
    const double rho2 = y1 * y1 * ia * ia + y2 * y2 * ib * ib;
    if (!(rho2 > 0)) return -minab;
    return std::sqrt(len2) * (1 - 1 / std::sqrt(rho2));
  }
  double cx, cy, ia, ib, c, s, minab;
};

struct Problem {
  std::vector<Eigen::Vector2d> free, hull;
  std::vector<double> weight;  // IRLS weights of the free points
  double la0 = 0, lb0 = 0, prior = 0, outside = 0;

  int Size() const { return static_cast<int>(free.size() + hull.size()) + 2; }

  void Residuals(const Params& p, Eigen::VectorXd* r) const {
    const Radial dist(FromParams(p));
    int k = 0;
    for (size_t i = 0; i < free.size(); ++i) (*r)[k++] = weight[i] * dist(free[i]);
    for (const Eigen::Vector2d& h : hull) (*r)[k++] = outside * std::max(0.0, dist(h));
    (*r)[k++] = prior * (p[2] - la0);
    (*r)[k++] = prior * (p[3] - lb0);
  }
};

double Sum2(const Eigen::VectorXd& r) { return r.squaredNorm(); }

}  // namespace

double RadialDistance(const Ellipse& e, const Eigen::Vector2d& p) { return Radial(e)(p); }

EllipseFit FitVisibleEllipse(const Silhouette& s, const FitOptions& o) {
  EllipseFit out;
  Problem pr;
  for (int i : ConvexHull2d(s.region_points)) pr.hull.push_back(s.region_points[i]);
  out.hull_points = static_cast<int>(pr.hull.size());
  out.mvee = ComputeMvee2d(pr.hull).ellipse;
  out.ellipse = out.mvee;
  const int nfree = static_cast<int>(s.free.size());
  const double share = s.edges() > 0 ? double(nfree) / s.edges() : 0;
  const size_t stride = std::max<size_t>(1, (s.free.size() + o.max_points - 1) / o.max_points);
  for (size_t i = 0; i < s.free.size(); i += stride) pr.free.push_back(s.free[i]);
  if (nfree >= o.min_free && share >= o.min_free_share) {
    Params p(out.mvee.cx, out.mvee.cy, std::log(out.mvee.a), std::log(out.mvee.b), out.mvee.theta);
    pr.la0 = p[2];
    pr.lb0 = p[3];
    pr.prior = o.prior_weight * out.mvee.a;
    pr.outside = o.outside_weight;
    pr.weight.assign(pr.free.size(), 1.0);
    const int m = pr.Size();
    Eigen::VectorXd r(m), rt(m);
    Eigen::MatrixXd J(m, 5);
    double lambda = 1e-3;
    for (int it = 0; it < o.iterations; ++it) {
      // IRLS weights (Huber) at the current ellipse.
      const Radial dist(FromParams(p));
      for (size_t i = 0; i < pr.free.size(); ++i) {
        const double d = std::abs(dist(pr.free[i]));
        pr.weight[i] = d <= o.huber_px ? 1.0 : std::sqrt(o.huber_px / d);
      }
      pr.Residuals(p, &r);
      const double cost = Sum2(r);
      const double steps[5] = {1e-4, 1e-4, 1e-6, 1e-6, 1e-6};
      for (int j = 0; j < 5; ++j) {
        Params pp = p, pm = p;
        pp[j] += steps[j];
        pm[j] -= steps[j];
        pr.Residuals(pp, &rt);
        J.col(j) = rt;
        pr.Residuals(pm, &rt);
        J.col(j) = (J.col(j) - rt) / (2 * steps[j]);
      }
      const Eigen::Matrix<double, 5, 5> JtJ = J.transpose() * J;
      const Params g = J.transpose() * r;
      bool accepted = false, improved = false;
      for (int tries = 0; tries < 8 && !accepted; ++tries) {
        Eigen::Matrix<double, 5, 5> A = JtJ;
        A.diagonal() += lambda * (JtJ.diagonal().array() + 1e-9).matrix();
        const Params step = A.ldlt().solve(-g);
        const Params q = p + step;
        if (!q.allFinite()) {
          lambda *= 10;
          continue;
        }
        pr.Residuals(q, &rt);
        const double c2 = Sum2(rt);
        if (c2 < cost) {
          p = q;
          lambda = std::max(1e-7, lambda * 0.3);
          accepted = true;
          improved = c2 < cost * (1 - 1e-7);  // else converged
        } else {
          lambda *= 10;
        }
      }
      if (!improved) break;
    }
    Ellipse e = FromParams(p);
    if (IsCanonical(Canonical(e))) {
      out.ellipse = Canonical(e);
      out.fitted = true;
    }
  }
  // Cover the visible region: grow about the centre.
  for (int pass = 0; pass < 4; ++pass) {
    double worst = -1;
    for (const Eigen::Vector2d& h : pr.hull) worst = std::max(worst, ImplicitValue(out.ellipse, h));
    if (worst <= 0) break;
    const double f = std::sqrt(1 + worst) * (1 + 1e-12 * (1 << pass));
    out.ellipse.a *= f;
    out.ellipse.b *= f;
  }
  // Fit quality.
  double sum2 = 0;
  bool sector[16] = {};
  const double c = std::cos(out.ellipse.theta), sn = std::sin(out.ellipse.theta);
  const Radial dist(out.ellipse);
  for (const Eigen::Vector2d& f : s.free) {
    const double d = dist(f);
    sum2 += d * d;
    const double dx = f.x() - out.ellipse.cx, dy = f.y() - out.ellipse.cy;
    const double t =
        std::atan2((-sn * dx + c * dy) / out.ellipse.b, (c * dx + sn * dy) / out.ellipse.a);
    sector[std::clamp(int((t + kPi) / (2 * kPi) * 16), 0, 15)] = true;
  }
  out.rms_px = nfree > 0 ? std::sqrt(sum2 / nfree) : 0;
  out.coverage = std::count(sector, sector + 16, true) / 16.0;
  return out;
}

}  // namespace occ
