// SPDX-License-Identifier: Apache-2.0
#include "mesh/soup_mesh.h"

#include "mesh/openmesh_log.h"
#include "mesh/twin_vertices.h"

namespace meshsimp {

FaceCopies add_face_with_copies(TriMesh& mesh, const OpenMesh::VertexHandle v[3]) {
  FaceCopies out;
  if (add_face_quietly(mesh, v[0], v[1], v[2]).is_valid()) return out;
  out.split = true;
  static const int subsets[] = {1, 2, 4, 3, 6, 5, 7};  // bit k: use a copy of corner k
  for (int subset : subsets) {
    OpenMesh::VertexHandle w[3];
    for (int k = 0; k < 3; ++k) {
      if (subset & (1 << k)) {
        if (!out.copies[k].is_valid()) {
          const Vec3 p = mesh.point(v[k]);  // by value: add_vertex may reallocate
          out.copies[k] = mesh.add_vertex(p);
        }
        w[k] = out.copies[k];
      } else {
        w[k] = v[k];
      }
    }
    if (add_face_quietly(mesh, w[0], w[1], w[2]).is_valid()) {
      out.used = subset;
      break;
    }
  }
  return out;
}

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
    const FaceCopies added = add_face_with_copies(mesh, v);
    if (!added.split) continue;
    ++out.split_faces;
    for (int k = 0; k < 3; ++k) {
      if (added.copies[k].is_valid()) mesh.property(out.source, added.copies[k]) = mesh.property(out.source, v[k]);
      if (added.used & (1 << k)) out.split_source[triangles[3 * f + k]] = 1;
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

namespace meshsimp {

TriMesh twinned_mesh(SoupMesh soup) {
  TriMesh& mesh = soup.mesh;
  if (soup.split_faces > 0) {
    OpenMesh::VPropHandleT<std::uint32_t> twin;
    mesh.add_property(twin, kTwinProperty);
    for (const auto v : mesh.vertices()) {
      const std::uint32_t source = mesh.property(soup.source, v);
      mesh.property(twin, v) = soup.split_source[source] ? source : kNoTwin;
    }
  }
  mesh.remove_property(soup.source);
  return std::move(mesh);
}

}  // namespace meshsimp
