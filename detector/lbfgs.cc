#include "detector/lbfgs.h"

#include <Eigen/Dense>
#include <cmath>
#include <deque>

namespace occ {

LbfgsResult MinimiseLbfgs(const Objective& f, Eigen::VectorXd* x, const LbfgsOptions& o) {
  LbfgsResult out;
  const Eigen::Index n = x->size();
  Eigen::VectorXd g(n), g_new(n), x_new(n);
  double fx = f(*x, &g);
  std::deque<Eigen::VectorXd> S, Y;
  std::deque<double> rho;
  for (out.iterations = 0; out.iterations < o.max_iterations; ++out.iterations) {
    if (g.lpNorm<Eigen::Infinity>() <= o.gradient_tol * (1 + std::abs(fx))) {
      out.converged = true;
      break;
    }
    // Two-loop recursion.
    Eigen::VectorXd q = g;
    std::vector<double> alpha(S.size());
    for (int i = static_cast<int>(S.size()) - 1; i >= 0; --i) {
      alpha[i] = rho[i] * S[i].dot(q);
      q -= alpha[i] * Y[i];
    }
    if (!S.empty()) q *= S.back().dot(Y.back()) / Y.back().squaredNorm();
    for (size_t i = 0; i < S.size(); ++i) {
      const double beta = rho[i] * Y[i].dot(q);
      q += (alpha[i] - beta) * S[i];
    }
    Eigen::VectorXd d = -q;
    double slope = g.dot(d);
    if (!(slope < 0)) {  // not a descent direction: restart
      S.clear();
      Y.clear();
      rho.clear();
      d = -g;
      slope = -g.squaredNorm();
    }
    double t = S.empty() ? 1 / std::max(1.0, g.norm()) : 1.0;
    double f_new = 0;
    bool accepted = false;
    for (int k = 0; k < 40; ++k, t *= 0.5) {
      x_new = *x + t * d;
      f_new = f(x_new, &g_new);
      if (std::isfinite(f_new) && f_new <= fx + 1e-4 * t * slope) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    const Eigen::VectorXd s = x_new - *x, y = g_new - g;
    const double sy = s.dot(y);
    if (sy > 1e-12 * s.norm() * y.norm()) {
      S.push_back(s);
      Y.push_back(y);
      rho.push_back(1 / sy);
      if (static_cast<int>(S.size()) > o.memory) {
        S.pop_front();
        Y.pop_front();
        rho.pop_front();
      }
    }
    const bool tiny = std::abs(fx - f_new) <= 1e-15 * (1 + std::abs(fx));
    *x = x_new;
    g = g_new;
    fx = f_new;
    if (tiny) {
      out.converged = true;
      break;
    }
  }
  out.value = fx;
  return out;
}

}  // namespace occ
