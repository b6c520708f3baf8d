#include "mesh/soup_mesh.h"

namespace meshsimp {

SoupMesh build_soup_mesh(const std::vector<double>& positions, const std::vector<std::uint32_t>& triangles) {
  SoupMesh out;
  TriMesh& mesh = out.mesh;
  mesh.add_property(out.source);
  const std::size_t nv = positions.size() / 3, nf = triangles.size() / 3;
  out.split_source.assign(nv, 0);
  mesh.reserve(nv, nf * 3 / 2 + 3, nf);
  using VH = TriMesh::VertexHandle;
  for (std::size_t i = 0; i < nv; ++i) {
    const VH v = mesh.add_vertex(Vec3(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]));
    mesh.property(out.source, v) = static_cast<std::uint32_t>(i);
  }
  for (std::size_t f = 0; f < nf; ++f) {
    const VH v[3] = {VH(static_cast<int>(triangles[3 * f])), VH(static_cast<int>(triangles[3 * f + 1])),
                     VH(static_cast<int>(triangles[3 * f + 2]))};
    TriMesh::FaceHandle fh = mesh.add_face(v[0], v[1], v[2]);
    if (!fh.is_valid()) {
      ++out.split_faces;
      VH copy[3];
      static const int subsets[] = {1, 2, 4, 3, 6, 5, 7};  // bit k: use a copy of corner k
      for (int subset : subsets) {
        VH w[3];
        for (int k = 0; k < 3; ++k) {
          if (subset & (1 << k)) {
            if (!copy[k].is_valid()) {
              const Vec3 p = mesh.point(v[k]);  // by value: add_vertex may reallocate
              copy[k] = mesh.add_vertex(p);
              mesh.property(out.source, copy[k]) = mesh.property(out.source, v[k]);
            }
            w[k] = copy[k];
          } else {
            w[k] = v[k];
          }
        }
        fh = mesh.add_face(w[0], w[1], w[2]);
        if (fh.is_valid()) {
          for (int k = 0; k < 3; ++k)
            if (subset & (1 << k)) out.split_source[triangles[3 * f + k]] = 1;
          break;
        }
      }
    }
  }
  // Drop isolated vertices (unreferenced soup vertices, unused copies).
  bool any = false;
  for (auto v : mesh.vertices())
    if (mesh.is_isolated(v)) mesh.delete_vertex(v, false), any = true;
  if (any) mesh.garbage_collection();
  return out;
}

TriMesh plain_mesh(SoupMesh soup) {
  soup.mesh.remove_property(soup.source);
  return std::move(soup.mesh);
}

}  // namespace meshsimp
