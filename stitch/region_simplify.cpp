#include "stitch/region_simplify.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "stitch/soup_mesh.h"

namespace meshsimp {

MeshPiece simplify_region(const RegionData& region, const RegionSimplifyOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::uint32_t> triangles = region.triangles;
  triangles.insert(triangles.end(), region.halo.begin(), region.halo.end());
  std::vector<std::uint8_t> tags(region.triangles.size() / 3, 0);
  tags.resize(triangles.size() / 3, 1);
  SoupMesh soup = build_soup_mesh(region.positions, triangles, tags);
  TriMesh& mesh = soup.mesh;

  SimplifyOptions engine = options.engine;
  engine.target_ratio = 0;
  engine.target_faces = 0;
  engine.target_vertices = 0;
  engine.max_error = options.max_error;
  engine.frozen.assign(mesh.n_vertices(), 0);
  std::size_t free_vertices = 0;
  for (auto v : mesh.vertices()) {
    const std::uint32_t s = mesh.property(soup.source, v);
    const bool frozen = region.roles[s] != kInterior || soup.split_source[s];
    engine.frozen[v.idx()] = frozen;
    free_vertices += !frozen;
  }
  const std::size_t keep =
      options.keep_fraction > 0 ? static_cast<std::size_t>(std::llround(options.keep_fraction * free_vertices)) : 0;
  SimplifyResult result;
  result.input_vertices = result.vertices = mesh.n_vertices();
  result.input_faces = result.faces = mesh.n_faces();
  result.stop_reason = "nothing to do";
  const bool count_target = options.keep_fraction > 0 && keep < free_vertices;
  if (free_vertices > 0 && (count_target || (options.keep_fraction == 0 && std::isfinite(options.max_error)))) {
    if (count_target) engine.target_vertices = mesh.n_vertices() - free_vertices + keep;
    result = simplify(mesh, engine);
  }

  // Own faces only, vertices sorted by global id.
  std::vector<std::pair<std::uint64_t, int>> used;  // (global id, mesh vertex)
  std::vector<int> index(mesh.n_vertices(), -1);
  for (auto f : mesh.faces())
    if (mesh.property(soup.tag, f) == 0)
      for (auto v : mesh.fv_range(f))
        if (index[v.idx()] < 0) {
          index[v.idx()] = 0;
          used.emplace_back(region.ids[mesh.property(soup.source, v)], v.idx());
        }
  // A vertex copied by the soup builder shares its id with the original; both
  // are frozen, so they sit at the same position and merge here.
  std::sort(used.begin(), used.end());
  MeshPiece piece;
  for (std::size_t i = 0; i < used.size(); ++i) {
    const auto [id, v] = used[i];
    if (i == 0 || used[i - 1].first != id) {
      const Vec3 p = mesh.point(TriMesh::VertexHandle(v));
      piece.positions.insert(piece.positions.end(), {p[0], p[1], p[2]});
      piece.ids.push_back(id);
      piece.frozen.push_back(region.roles[mesh.property(soup.source, TriMesh::VertexHandle(v))] == kBoundary);
    }
    index[v] = static_cast<int>(piece.ids.size() - 1);
  }
  for (auto f : mesh.faces())
    if (mesh.property(soup.tag, f) == 0)
      for (auto v : mesh.fv_range(f)) piece.triangles.push_back(static_cast<std::uint32_t>(index[v.idx()]));
  piece.stats = {{"input_vertices", region.vertex_count()},
                 {"input_faces", region.triangles.size() / 3},
                 {"halo_faces", region.halo.size() / 3},
                 {"free_vertices", free_vertices},
                 {"vertices", piece.vertex_count()},
                 {"faces", piece.face_count()},
                 {"collapses", result.collapses},
                 {"estimated_rms", result.estimated_rms},
                 {"stop_reason", result.stop_reason},
                 {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
  return piece;
}

}  // namespace meshsimp
