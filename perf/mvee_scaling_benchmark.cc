// MVEE time against vertex count (issue 17, point 4), not in ctest: ComputeMvee alone (the
// points in memory, no mesh loading), and ConvexHullVertices (CGAL, exact predicates) apart, on
// points on the surface of an ellipsoid (semi-axes 50, 30, 20, rotated and shifted): a random
// cloud, every point on the boundary (the MVEE's hardest case: none is interior), and the same
// cloud pushed inwards by a random factor in [0.9, 1] except 1 point in 100, closer to a mesh.
//
//   mvee_scaling_benchmark [--repeats R] [N...]   (default 1000 10000 100000 1000000)
//
// Prints per N and kind: the median over R runs of wall and thread-CPU ms of each, the MVEE's
// working set and iterations, and the largest normalised radius squared (<= 1: all inside).
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "geometry/mvee.h"

namespace {

double ThreadCpuMs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * t.tv_sec + 1e-6 * t.tv_nsec;
}

struct Ms {
  double wall = 0, cpu = 0;
};

template <typename Fn>
Ms Time(Fn&& fn) {
  const double c0 = ThreadCpuMs();
  const auto t0 = std::chrono::steady_clock::now();
  fn();
  const auto t1 = std::chrono::steady_clock::now();
  return {std::chrono::duration<double, std::milli>(t1 - t0).count(), ThreadCpuMs() - c0};
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<Eigen::Vector3d> Cloud(int n, bool interior) {
  std::mt19937_64 rng(17 + n);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0.9, 1.0);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()) *
                             Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d axes(50, 30, 20), shift(10, -5, 3);
  std::vector<Eigen::Vector3d> p(n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d d(g(rng), g(rng), g(rng));
    d.normalize();
    const double s = interior && i % 100 != 0 ? u(rng) : 1.0;
    p[i] = R * (s * axes.cwiseProduct(d)) + shift;
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  std::vector<int> sizes;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else {
      sizes.push_back(std::atoi(a.c_str()));
    }
  }
  if (sizes.empty()) sizes = {1000, 10000, 100000, 1000000};
  std::printf(
      "| kind | vertices | MVEE wall ms | MVEE CPU ms | CPU us / vertex | working set | "
      "iterations | max r^2 | hull CPU ms | hull vertices |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const bool interior : {false, true}) {
    for (const int n : sizes) {
      const std::vector<Eigen::Vector3d> pts = Cloud(n, interior);
      occ::MveeResult r;
      std::vector<double> wall, cpu, hull;
      size_t hull_n = 0;
      for (int k = 0; k < repeats; ++k) {
        const Ms t = Time([&] { r = occ::ComputeMvee(pts); });
        wall.push_back(t.wall);
        cpu.push_back(t.cpu);
        const Ms h = Time([&] { hull_n = occ::ConvexHullVertices(pts).size(); });
        hull.push_back(h.cpu);
      }
      double worst = 0;
      for (const auto& v : pts) worst = std::max(worst, NormalisedRadiusSquared(r.ellipsoid, v));
      std::printf("| %s | %d | %.2f | %.2f | %.3f | %d | %d | %.12f | %.1f | %zu |\n",
                  interior ? "near surface" : "on surface", n, Median(wall), Median(cpu),
                  1e3 * Median(cpu) / n, r.working_set, r.iterations, worst, Median(hull), hull_n);
      std::fflush(stdout);
    }
  }
  return 0;
}
