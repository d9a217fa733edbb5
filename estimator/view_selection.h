// Which views of a scene's sequence an estimation uses (issue 5): the same
// subset for every method and every object of the scene.
//
//  - all views (the default);
//  - K views (or round(R N), at least 1) spread evenly along the sequence:
//    the views at positions floor(j N / K), j = 0..K-1, of the N image ids in
//    increasing order (ratio 1/2 keeps every second view, 1/4 every fourth);
//  - with a view seed, K views drawn uniformly without replacement instead,
//    a pure function of (view seed, scene id) (Purpose::kViewSubset).
// K larger than N keeps all N.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace occ {

struct ViewSelection {
  int views = 0;          // K; 0: not set
  double view_ratio = 0;  // R in (0, 1]; 0: not set
  std::optional<uint64_t> view_seed;

  bool all() const { return views == 0 && view_ratio == 0; }
  // "" when valid, else what is wrong (K and R both set, R outside (0, 1],
  // K < 0).
  std::string Problem() const;
  // The number of views kept out of n.
  int Count(int n) const;
};

// The kept image ids, in increasing order. im_ids must be increasing.
std::vector<int> SelectViews(const std::vector<int>& im_ids, const ViewSelection& selection,
                             int scene_id);

}  // namespace occ
