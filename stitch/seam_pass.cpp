#include "stitch/seam_pass.h"

#include <vector>

#include "stitch/soup_mesh.h"

namespace meshsimp {

TriMesh seam_pass(const MeshPiece& stitched, const SimplifyOptions& options, SimplifyResult* result, int band_rings) {
  SoupMesh soup = build_soup_mesh(stitched.positions, stitched.triangles);
  TriMesh& mesh = soup.mesh;
  SimplifyOptions engine = options;
  engine.target_ratio = 0;  // a ratio of the input is the caller's to convert
  engine.frozen.clear();
  SimplifyResult r;
  r.input_vertices = mesh.n_vertices();
  r.input_faces = mesh.n_faces();
  std::size_t collapses = 0;
  if (band_rings >= 0) {
    // Ring distance from the seam, by breadth-first search.
    std::vector<int> ring(mesh.n_vertices(), -1);
    std::vector<TriMesh::VertexHandle> frontier;
    for (auto v : mesh.vertices())
      if (stitched.frozen[mesh.property(soup.source, v)]) ring[v.idx()] = 0, frontier.push_back(v);
    for (int k = 1; k <= band_rings && !frontier.empty(); ++k) {
      std::vector<TriMesh::VertexHandle> next;
      for (auto v : frontier)
        for (auto w : mesh.vv_range(v))
          if (ring[w.idx()] < 0) ring[w.idx()] = k, next.push_back(w);
      frontier.swap(next);
    }
    engine.frozen.resize(mesh.n_vertices());
    for (std::size_t i = 0; i < ring.size(); ++i) engine.frozen[i] = ring[i] < 0;
    r = simplify(mesh, engine);
    collapses = r.collapses;
    const bool reached = (engine.target_vertices > 0 && mesh.n_vertices() <= engine.target_vertices) ||
                         (engine.target_faces > 0 && mesh.n_faces() <= engine.target_faces) ||
                         r.stop_reason == "max error";
    if (reached) {
      if (result) *result = r;
      mesh.remove_property(soup.source);
      mesh.remove_property(soup.tag);
      return std::move(mesh);
    }
    engine.frozen.clear();
  }
  const std::size_t input_vertices = r.input_vertices, input_faces = r.input_faces;
  r = simplify(mesh, engine);
  r.collapses += collapses;
  r.input_vertices = input_vertices;
  r.input_faces = input_faces;
  if (result) *result = r;
  mesh.remove_property(soup.source);
  mesh.remove_property(soup.tag);
  return std::move(mesh);
}

}  // namespace meshsimp
