#include "local_simplify/face_lattice.h"

#include <map>
#include <utility>

namespace meshsimp {

FaceLattice make_face_lattice(int level) {
  FaceLattice lattice;
  lattice.level = level;
  const int n = 1 << level;
  std::map<std::pair<int, int>, int> index;  // lattice point (i, j) -> position
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      index[{i, j}] = static_cast<int>(lattice.barycentric.size());
      // Point (i, j) = corner0 + i/n (corner1 - corner0) + j/n (corner2 - corner0).
      lattice.barycentric.push_back({double(n - i - j) / n, double(i) / n, double(j) / n});
      lattice.corner.push_back(i == 0 && j == 0 ? 0 : i == n ? 1 : j == n ? 2 : -1);
    }
  lattice.weight.assign(lattice.barycentric.size(), 0.0);
  const double share = 1.0 / (3.0 * n * n);  // a third of one sub-triangle's area fraction
  for (int i = 0; i < n; ++i)
    for (int j = 0; i + j < n; ++j) {
      for (auto p : {std::pair{i, j}, std::pair{i + 1, j}, std::pair{i, j + 1}}) lattice.weight[index[p]] += share;
      if (i + j + 2 <= n)
        for (auto p : {std::pair{i + 1, j}, std::pair{i, j + 1}, std::pair{i + 1, j + 1}})
          lattice.weight[index[p]] += share;
    }
  return lattice;
}

}  // namespace meshsimp
