// SPDX-License-Identifier: Apache-2.0
// peer_convert IN OUT: rewrite a mesh file as a plain triangle soup in the
// format of OUT's extension (binary PLY for .ply), keeping every vertex and
// face as they are (no welding, no repair; polygons fan-triangulated).
// Used by the harness for tools whose reader fails on an input format
// (MeshLab 2020.09's OBJ importer asserts on kitten.obj).
#include "peer_common.h"

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: peer_convert IN OUT\n";
    return 2;
  }
  std::vector<peers::Point> pts;
  std::vector<std::array<std::size_t, 3>> tris;
  if (!peers::read_triangle_soup(argv[1], pts, tris)) {
    std::cerr << "peer_convert: cannot read " << argv[1] << "\n";
    return 1;
  }
  std::vector<std::vector<std::size_t>> faces;
  faces.reserve(tris.size());
  for (const auto& t : tris) faces.push_back({t[0], t[1], t[2]});
  if (!CGAL::IO::write_polygon_soup(argv[2], pts, faces, CGAL::parameters::stream_precision(17))) {
    std::cerr << "peer_convert: cannot write " << argv[2] << "\n";
    return 1;
  }
  return 0;
}
