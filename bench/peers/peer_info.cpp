// SPDX-License-Identifier: Apache-2.0
// peer_info FILE -> prints "file_vertices referenced_vertices faces".
#include "peer_common.h"

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: peer_info FILE\n";
    return 2;
  }
  std::vector<peers::Point> pts;
  std::vector<std::array<std::size_t, 3>> tris;
  if (!peers::read_triangle_soup(argv[1], pts, tris)) {
    std::cerr << "peer_info: cannot read " << argv[1] << "\n";
    return 1;
  }
  std::vector<char> used(pts.size(), 0);
  for (const auto& t : tris)
    for (auto i : t) used[i] = 1;
  std::size_t ref = 0;
  for (char u : used) ref += u;
  std::cout << pts.size() << " " << ref << " " << tris.size() << "\n";
  return 0;
}
