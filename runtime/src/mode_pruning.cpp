#include "mode_pruning.h"

#include <algorithm>
#include <numeric>

namespace trajrt::detail {

int select_modes(const float* pz, int K, double mass_eps, int topk, unsigned char* kept, int* order) {
  std::iota(order, order + K, 0);
  // Ties by index: the order std::stable_sort gives, without its temporary buffer (an
  // allocation inside predict()).
  std::sort(order, order + K, [&](int a, int b) { return pz[a] != pz[b] ? pz[a] > pz[b] : a < b; });
  std::fill(kept, kept + K, static_cast<unsigned char>(0));
  const int limit = topk > 0 ? std::min(topk, K) : K;
  double mass = 0.0;
  int n = 0;
  while (n < limit) {
    kept[order[n]] = 1;
    mass += static_cast<double>(pz[order[n]]);
    ++n;
    if (mass_eps > 0.0 && mass >= 1.0 - mass_eps) break;
  }
  return n;
}

}  // namespace trajrt::detail
