// SPDX-License-Identifier: Apache-2.0
// Shared helpers for the peer CLIs: argument parsing and polygon-soup I/O.
#pragma once
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace peers {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

struct Args {
  std::string in, out;
  std::size_t target = 0;
};

inline Args parse_args(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s IN OUT TARGET_VERTICES\n", argv[0]);
    std::exit(2);
  }
  Args a;
  a.in = argv[1];
  a.out = argv[2];
  char* end = nullptr;
  long long t = std::strtoll(argv[3], &end, 10);
  if (!end || *end != '\0' || t < 3) {
    std::fprintf(stderr, "%s: bad TARGET_VERTICES '%s' (need an integer >= 3)\n", argv[0], argv[3]);
    std::exit(2);
  }
  a.target = static_cast<std::size_t>(t);
  return a;
}

// Read any PLY/OFF/OBJ/STL as a soup and fan-triangulate polygons.
inline bool read_triangle_soup(const std::string& path, std::vector<Point>& pts,
                               std::vector<std::array<std::size_t, 3>>& tris) {
  std::vector<std::vector<std::size_t>> polys;
  if (!CGAL::IO::read_polygon_soup(path, pts, polys)) return false;
  tris.clear();
  tris.reserve(polys.size());
  for (const auto& p : polys)
    for (std::size_t k = 2; k < p.size(); ++k) {
      if (p[0] >= pts.size() || p[k - 1] >= pts.size() || p[k] >= pts.size()) return false;
      tris.push_back({p[0], p[k - 1], p[k]});
    }
  return true;
}

}  // namespace peers
