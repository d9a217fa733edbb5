// Limited-memory BFGS with a backtracking (Armijo) line search, for the small
// smooth problems of detector training. Deterministic: no randomness, fixed
// operation order.
#pragma once

#include <Eigen/Core>
#include <functional>

namespace occ {

struct LbfgsOptions {
  int memory = 10;
  int max_iterations = 2000;
  double gradient_tol = 1e-9;  // stop when |g|_inf <= tol (1 + |f|)
};

struct LbfgsResult {
  double value = 0;
  int iterations = 0;
  bool converged = false;
};

// f returns the value and writes the gradient.
using Objective = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd* grad)>;

LbfgsResult MinimiseLbfgs(const Objective& f, Eigen::VectorXd* x, const LbfgsOptions& options = {});

}  // namespace occ
