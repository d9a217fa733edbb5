#include "estimator/view_selection.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "util/random.h"

namespace occ {

std::string ViewSelection::Problem() const {
  if (views < 0) return "--views must be at least 1";
  if (views > 0 && view_ratio != 0) {
    return "--views and --view-ratio exclude each other";
  }
  if (view_ratio != 0 && !(view_ratio > 0 && view_ratio <= 1)) {
    return "--view-ratio must be in (0, 1]";
  }
  return "";
}

int ViewSelection::Count(int n) const {
  if (n <= 0) return 0;
  int k = n;
  if (views > 0) k = views;
  if (view_ratio > 0) k = static_cast<int>(std::lround(view_ratio * n));
  return std::clamp(k, 1, n);
}

std::vector<int> SelectViews(const std::vector<int>& im_ids, const ViewSelection& selection,
                             int scene_id) {
  const int n = static_cast<int>(im_ids.size());
  const int k = selection.Count(n);
  if (k >= n) return im_ids;
  std::vector<int> out;
  out.reserve(k);
  if (selection.view_seed) {
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    Rng rng(
        DeriveSeed(*selection.view_seed, static_cast<uint64_t>(scene_id), 0, Purpose::kViewSubset));
    for (int j = 0; j < k; ++j) {  // partial Fisher-Yates
      std::swap(order[j], order[rng.UniformInt(j, n - 1)]);
    }
    std::sort(order.begin(), order.begin() + k);
    for (int j = 0; j < k; ++j) out.push_back(im_ids[order[j]]);
    return out;
  }
  for (int j = 0; j < k; ++j) {
    out.push_back(im_ids[static_cast<size_t>((static_cast<int64_t>(j) * n) / k)]);
  }
  return out;
}

}  // namespace occ
