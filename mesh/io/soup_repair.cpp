// SPDX-License-Identifier: Apache-2.0
#include "mesh/io/soup_repair.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <tuple>
#include <unordered_set>

#include "mesh/bounding_box.h"
#include "mesh/errors.h"
#include "mesh/openmesh_log.h"
#include "mesh/soup_mesh.h"
#include "mesh/twin_vertices.h"

namespace meshsimp::io {

std::size_t orient_consistently(std::vector<std::array<int, 3>>& triangles) {
  struct Use {
    int lo, hi;
    std::uint32_t face;
    bool forward;  // the face walks the edge lo -> hi
    bool operator<(const Use& o) const { return std::tie(lo, hi, face) < std::tie(o.lo, o.hi, o.face); }
  };
  std::vector<Use> uses;
  uses.reserve(3 * triangles.size());
  for (std::uint32_t f = 0; f < triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[f][k], b = triangles[f][(k + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), f, a < b});
    }
  std::sort(uses.begin(), uses.end());
  // Neighbour across each two-face edge, and whether the two agree.
  std::vector<std::array<std::pair<std::uint32_t, bool>, 3>> neighbour(
      triangles.size(), {std::pair{UINT32_MAX, false}, std::pair{UINT32_MAX, false}, std::pair{UINT32_MAX, false}});
  std::vector<std::uint8_t> slots(triangles.size(), 0);
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    if (j - i == 2) {
      const Use &u = uses[i], &w = uses[i + 1];
      const bool consistent = u.forward != w.forward;
      if (slots[u.face] < 3) neighbour[u.face][slots[u.face]++] = {w.face, consistent};
      if (slots[w.face] < 3) neighbour[w.face][slots[w.face]++] = {u.face, consistent};
    }
    i = j;
  }
  std::vector<std::int8_t> flip(triangles.size(), -1);  // -1 unvisited, 0 keep, 1 flip
  std::size_t flipped = 0;
  std::vector<std::uint32_t> patch;
  for (std::uint32_t seed = 0; seed < triangles.size(); ++seed) {
    if (flip[seed] >= 0) continue;
    patch.clear();
    patch.push_back(seed);
    flip[seed] = 0;
    std::size_t flips = 0;
    for (std::size_t head = 0; head < patch.size(); ++head) {
      const std::uint32_t f = patch[head];
      for (int k = 0; k < slots[f]; ++k) {
        const auto [g, consistent] = neighbour[f][k];
        if (flip[g] >= 0) continue;
        flip[g] = static_cast<std::int8_t>(consistent ? flip[f] : 1 - flip[f]);
        flips += flip[g];
        patch.push_back(g);
      }
    }
    const bool invert = 2 * flips > patch.size();
    for (std::uint32_t f : patch) {
      if (invert) flip[f] = static_cast<std::int8_t>(1 - flip[f]);
      if (flip[f]) {
        std::swap(triangles[f][1], triangles[f][2]);
        ++flipped;
      }
    }
  }
  return flipped;
}

namespace {

struct TriangleKey {
  int a, b, c;  // sorted
  bool operator==(const TriangleKey& o) const { return a == o.a && b == o.b && c == o.c; }
};
struct TriangleKeyHash {
  std::size_t operator()(const TriangleKey& k) const {
    std::uint64_t h = static_cast<std::uint32_t>(k.a);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.b);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.c);
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

// Whether t is a new, non-degenerate triangle; a dropped one is counted.
bool keep_triangle(const std::array<int, 3>& t, std::unordered_set<TriangleKey, TriangleKeyHash>& seen,
                   ReadReport* report) {
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
    ++report->degenerate_faces_dropped;
    return false;
  }
  std::array<int, 3> s = t;
  std::sort(s.begin(), s.end());
  if (!seen.insert(TriangleKey{s[0], s[1], s[2]}).second) {
    ++report->duplicate_faces_dropped;
    return false;
  }
  return true;
}

}  // namespace

std::vector<std::array<int, 3>> soup_triangles(const std::string& path, const SoupImporter& soup, ReadReport* report) {
  const std::size_t nv = soup.points.size();
  for (std::size_t i = 0; i < nv; ++i) {
    const Vec3& p = soup.points[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) throw_non_finite(path, i, p);
  }
  check_coordinate_range(path, soup.points);
  // Fan-triangulate, drop triangles with a repeated corner and exact
  // duplicates (same corner set, either orientation).
  std::vector<std::array<int, 3>> triangles;
  triangles.reserve(soup.starts.size());
  std::unordered_set<TriangleKey, TriangleKeyHash> seen;
  seen.reserve(soup.starts.size() * 2);
  for (std::size_t f = 0; f < soup.starts.size(); ++f) {
    const std::size_t b = soup.starts[f];
    const std::size_t e = f + 1 < soup.starts.size() ? soup.starts[f + 1] : soup.corners.size();
    for (std::size_t k = b; k < e; ++k) {
      const int v = soup.corners[k];
      if (v < 0)
        throw InputError(path + ": face " + std::to_string(f) + " (counting from 0) has a negative vertex index " +
                         std::to_string(v));
      if (static_cast<std::size_t>(v) >= nv)
        throw InputError(path + ": face " + std::to_string(f) + " (counting from 0) refers to vertex " +
                         std::to_string(v) + " but the file has only " + std::to_string(nv) + " vertices");
    }
    const std::size_t n = e - b;
    if (n < 3) {
      ++report->degenerate_faces_dropped;
      continue;
    }
    if (n > 3) ++report->polygons_triangulated;
    for (std::size_t k = 1; k + 1 < n; ++k) {
      const std::array<int, 3> t{soup.corners[b], soup.corners[b + k], soup.corners[b + k + 1]};
      if (keep_triangle(t, seen, report)) triangles.push_back(t);
    }
  }
  if (triangles.empty()) {
    if (soup.starts.empty())
      throw InputError(path + ": not a mesh file (no faces read; " + std::to_string(nv) + " vertices)");
    throw InputError(path + ": no usable faces (all " + std::to_string(soup.starts.size()) + " faces are degenerate)");
  }
  return triangles;
}

std::vector<int> weld_map(const std::vector<Vec3>& points, const std::vector<std::uint8_t>& used, double tolerance,
                          const std::vector<std::uint32_t>* weld_class) {
  std::vector<int> to(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) to[i] = static_cast<int>(i);
  auto class_of = [&](std::size_t i) -> double { return weld_class ? (*weld_class)[i] : 0.0; };
  if (tolerance == 0) {
    std::map<std::array<double, 4>, int> first;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!used[i]) continue;
      const auto [it, inserted] =
          first.emplace(std::array<double, 4>{points[i][0], points[i][1], points[i][2], class_of(i)}, i);
      if (!inserted) to[i] = it->second;
    }
    return to;
  }
  // Cells of size tolerance: a point within tolerance of p lies in p's cell or
  // one of its 26 neighbours. Representatives only (vertices not welded).
  std::map<std::array<long long, 3>, std::vector<int>> cells;
  const double t2 = tolerance * tolerance;
  auto cell_of = [&](const Vec3& p) {
    return std::array<long long, 3>{static_cast<long long>(std::floor(p[0] / tolerance)),
                                    static_cast<long long>(std::floor(p[1] / tolerance)),
                                    static_cast<long long>(std::floor(p[2] / tolerance))};
  };
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!used[i]) continue;
    const auto c = cell_of(points[i]);
    int best = -1;
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells.end()) continue;
          for (int r : it->second)
            if ((points[r] - points[i]).sqrnorm() <= t2 && class_of(r) == class_of(i) && (best < 0 || r < best))
              best = r;
        }
    if (best >= 0)
      to[i] = best;
    else
      cells[c].push_back(static_cast<int>(i));
  }
  return to;
}

namespace {

// Welds `triangles` in place by `to`, dropping the faces that become
// degenerate or duplicate (counted like the file's own).
void weld_triangles(const std::vector<int>& to, std::vector<std::array<int, 3>>* triangles, ReadReport* report) {
  std::unordered_set<TriangleKey, TriangleKeyHash> seen;
  seen.reserve(triangles->size() * 2);
  std::size_t kept = 0;
  for (std::size_t f = 0; f < triangles->size(); ++f) {
    std::array<int, 3> t = (*triangles)[f];
    for (int& v : t) v = to[v];
    if (keep_triangle(t, seen, report)) (*triangles)[kept++] = t;
  }
  triangles->resize(kept);
}

// Edges of the triangles with the faces using them, sorted by edge.
struct EdgeUse {
  int lo, hi;
  std::uint32_t face;
  bool operator<(const EdgeUse& o) const { return std::tie(lo, hi, face) < std::tie(o.lo, o.hi, o.face); }
};
std::vector<EdgeUse> edge_uses(const std::vector<std::array<int, 3>>& triangles) {
  std::vector<EdgeUse> uses;
  uses.reserve(3 * triangles.size());
  for (std::uint32_t f = 0; f < triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[f][k], b = triangles[f][(k + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), f});
    }
  std::sort(uses.begin(), uses.end());
  return uses;
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

// When an edge has three or more faces, OpenMesh links the first two it is
// given and the rest get copied corners: in file order that may cut the
// main surface and keep a fin. The order to link in: by patch (faces joined
// by two-face edges), largest patch first, file order within, so the big
// sheets are linked whole and the small pieces at their non-manifold edges
// get the copies. Empty (file order) when no edge has three faces.
std::vector<std::uint32_t> patch_order(const std::vector<std::array<int, 3>>& triangles) {
  const std::vector<EdgeUse> uses = edge_uses(triangles);
  std::vector<std::uint32_t> parent(triangles.size());
  for (std::uint32_t f = 0; f < parent.size(); ++f) parent[f] = f;
  bool complex_edge = false;
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    if (j - i == 2) {
      const std::uint32_t a = find_root(parent, uses[i].face), b = find_root(parent, uses[i + 1].face);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the root is the patch's first face
    }
    if (j - i > 2) complex_edge = true;
    i = j;
  }
  if (!complex_edge) return {};
  std::vector<std::uint32_t> size(triangles.size(), 0), root(triangles.size());
  for (std::uint32_t f = 0; f < triangles.size(); ++f) ++size[root[f] = find_root(parent, f)];
  std::vector<std::uint32_t> order(triangles.size());
  for (std::uint32_t f = 0; f < order.size(); ++f) order[f] = f;
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
    if (size[root[x]] != size[root[y]]) return size[root[x]] > size[root[y]];
    return root[x] < root[y];
  });
  return order;
}

// Welding joins what shares an edge, not what only touches: the vertices
// welded into one (`to`) are split again into the groups whose faces form
// one fan around the welded vertex (joined across an edge at it). A file
// that keeps two holes apart where they touch at a point keeps them so.
void split_point_contacts(const std::vector<std::array<int, 3>>& file_triangles, std::vector<int>* to) {
  const std::size_t nv = to->size();
  std::vector<std::uint8_t> welded(nv, 0);
  for (std::size_t i = 0; i < nv; ++i)
    if ((*to)[i] != static_cast<int>(i)) welded[i] = welded[(*to)[i]] = 1;
  // Per welded vertex, its faces; union the faces (and so the file vertices
  // at their corners) sharing a second welded corner.
  std::vector<std::pair<int, std::uint32_t>> at;  // (welded vertex, face)
  for (std::uint32_t f = 0; f < file_triangles.size(); ++f)
    for (int v : file_triangles[f])
      if (welded[v]) at.push_back({(*to)[v], f});
  std::sort(at.begin(), at.end());
  std::vector<std::uint32_t> parent(nv);  // over file vertices
  for (std::uint32_t i = 0; i < nv; ++i) parent[i] = i;
  auto corner_at = [&](std::uint32_t f, int w) {
    for (int v : file_triangles[f])
      if ((*to)[v] == w) return v;
    return -1;
  };
  for (std::size_t i = 0; i < at.size();) {
    std::size_t j = i;
    while (j < at.size() && at[j].first == at[i].first) ++j;
    const int w = at[i].first;
    // Faces around w sharing another (welded) corner are one fan there.
    std::vector<std::pair<int, std::uint32_t>> others;
    for (std::size_t k = i; k < j; ++k)
      for (int v : file_triangles[at[k].second])
        if ((*to)[v] != w) others.push_back({(*to)[v], at[k].second});
    std::sort(others.begin(), others.end());
    for (std::size_t k = 0; k + 1 < others.size(); ++k)
      if (others[k].first == others[k + 1].first) {
        const std::uint32_t a = find_root(parent, corner_at(others[k].second, w)),
                            b = find_root(parent, corner_at(others[k + 1].second, w));
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    i = j;
  }
  for (std::size_t i = 0; i < nv; ++i)
    if (welded[i]) (*to)[i] = static_cast<int>(find_root(parent, static_cast<std::uint32_t>(i)));
}

// Splits every vertex with more than one fan (faces joined across an edge at
// the vertex) in `corners` (vertex indices per face of `mesh`): the fan of
// its lowest face keeps it, every other fan gets a new index, numbered from
// mesh.n_vertices() on, whose origin is the vertex's. Returns the number of
// new indices.
std::size_t split_fans(const TriMesh& mesh, std::vector<std::array<int, 3>>* corners, std::vector<int>* origin) {
  std::vector<std::uint8_t> complex_vertex(mesh.n_vertices(), 0);
  bool any = false;
  for (const auto vh : mesh.vertices())
    if (!mesh.is_isolated(vh) && !mesh.is_manifold(vh)) complex_vertex[vh.idx()] = 1, any = true;
  if (!any) return 0;
  origin->resize(mesh.n_vertices(), -1);
  // (vertex, face) for the faces at each such vertex, by vertex.
  std::vector<std::pair<int, std::uint32_t>> at;
  for (std::uint32_t f = 0; f < corners->size(); ++f)
    for (int v : (*corners)[f])
      if (complex_vertex[v]) at.push_back({v, f});
  std::sort(at.begin(), at.end());
  std::size_t added = 0;
  std::vector<std::uint32_t> parent;  // over the faces at one vertex (positions in `at`)
  for (std::size_t i = 0; i < at.size();) {
    std::size_t j = i;
    while (j < at.size() && at[j].first == at[i].first) ++j;
    const int v = at[i].first;
    parent.resize(j - i);
    for (std::uint32_t k = 0; k < parent.size(); ++k) parent[k] = k;
    // Faces at v joined across an edge (v, w) of the mesh.
    for (std::size_t k = i; k < j; ++k) {
      const OpenMesh::FaceHandle f(static_cast<int>(at[k].second));
      for (const auto h : mesh.fh_range(f)) {
        if (mesh.from_vertex_handle(h).idx() != v && mesh.to_vertex_handle(h).idx() != v) continue;
        const auto g = mesh.face_handle(mesh.opposite_halfedge_handle(h));
        if (!g.is_valid()) continue;
        const auto other = std::lower_bound(at.begin() + i, at.begin() + j,
                                            std::pair<int, std::uint32_t>{v, static_cast<std::uint32_t>(g.idx())});
        if (other == at.begin() + j || other->second != static_cast<std::uint32_t>(g.idx())) continue;
        const std::uint32_t a = find_root(parent, static_cast<std::uint32_t>(k - i)),
                            b = find_root(parent, static_cast<std::uint32_t>(other - (at.begin() + i)));
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
    std::map<std::uint32_t, int> fan_vertex;  // fan root -> its vertex index
    for (std::size_t k = i; k < j; ++k) {
      const std::uint32_t f = at[k].second, root = find_root(parent, static_cast<std::uint32_t>(k - i));
      auto it = fan_vertex.find(root);
      if (it == fan_vertex.end()) {
        const int index = fan_vertex.empty() ? v : static_cast<int>(mesh.n_vertices() + added++);
        if (index != v) origin->push_back((*origin)[v]);
        it = fan_vertex.emplace(root, index).first;
      }
      for (int& c : (*corners)[f])
        if (c == v) c = it->second;
    }
    i = j;
  }
  return added;
}

// Groups of two or more vertices with the same origin get its index as their
// twin id; the others kNoTwin.
void mark_twins(TriMesh* mesh, const std::vector<int>& origin) {
  std::vector<std::uint32_t> members(*std::max_element(origin.begin(), origin.end()) + 1, 0);
  for (std::size_t i = 0; i < mesh->n_vertices(); ++i) ++members[origin[i]];
  OpenMesh::VPropHandleT<std::uint32_t> twin;
  mesh->add_property(twin, kTwinProperty);
  for (const auto vh : mesh->vertices()) {
    const int o = origin[vh.idx()];
    mesh->property(twin, vh) = members[o] > 1 ? static_cast<std::uint32_t>(o) : kNoTwin;
  }
}

}  // namespace

TriMesh build_mesh(const std::string& path, const SoupImporter& soup, ReadReport* report,
                   std::vector<std::uint32_t>* source, const ReadOptions& options,
                   const std::vector<std::uint32_t>* weld_class, std::vector<int>* welded_to) {
  const std::size_t nv = soup.points.size();
  std::vector<std::array<int, 3>> triangles = soup_triangles(path, soup, report);
  if (options.weld_tolerance >= 0) {
    std::vector<std::uint8_t> used(nv, 0);
    for (const auto& t : triangles)
      for (int v : t) used[v] = 1;
    double tolerance = options.weld_tolerance;
    if (options.weld_percent && tolerance > 0) {
      BoundingBox box;
      for (std::size_t i = 0; i < nv; ++i)
        if (used[i]) box.add(soup.points[i]);
      tolerance *= box.diagonal() / 100;
    }
    std::vector<int> to = weld_map(soup.points, used, tolerance, weld_class);
    split_point_contacts(triangles, &to);
    if (welded_to && weld_class) {  // positions join whatever their wedges' attributes
      *welded_to = weld_map(soup.points, used, tolerance);
      split_point_contacts(triangles, welded_to);
    } else if (welded_to) {
      *welded_to = to;
    }
    for (std::size_t i = 0; i < nv; ++i)
      if (to[i] != static_cast<int>(i)) ++report->vertices_welded;
    if (report->vertices_welded > 0) {
      weld_triangles(to, &triangles, report);
      if (triangles.empty()) throw InputError(path + ": no usable faces (all faces are degenerate after welding)");
    }
  }
  report->faces_reoriented = orient_consistently(triangles);
  const std::vector<std::uint32_t> order = patch_order(triangles);
  // Keep referenced vertices only, in file order.
  std::vector<int> remap(nv, -1);
  for (const auto& t : triangles)
    for (int v : t) remap[v] = 0;
  TriMesh mesh;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < nv; ++i)
    if (remap[i] == 0) ++kept;
  mesh.reserve(kept, kept * 3, triangles.size());
  std::vector<std::uint32_t> from;  // soup vertex of each mesh vertex
  for (std::size_t i = 0; i < nv; ++i)
    if (remap[i] == 0) {
      remap[i] = mesh.add_vertex(soup.points[i]).idx();
      from.push_back(static_cast<std::uint32_t>(i));
    }
  report->unreferenced_vertices_removed = nv - kept;
  {
    BoundingBox box;
    for (std::size_t i = 0; i < nv; ++i)
      if (remap[i] >= 0) box.add(soup.points[i]);
    check_extent(path, (box.hi - box.lo).max());
  }
  // Faces OpenMesh cannot link get copies of some corners (add_face_with_copies);
  // copies made for a failed attempt but not used in the end are dropped below.
  std::size_t spare_copies = 0;
  // The mesh vertex each vertex is a copy of (itself for the file's own).
  std::vector<int> origin(kept);
  for (std::size_t i = 0; i < kept; ++i) origin[i] = static_cast<int>(i);
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[order.empty() ? i : order[i]];
    const OpenMesh::VertexHandle v[3] = {OpenMesh::VertexHandle(remap[t[0]]), OpenMesh::VertexHandle(remap[t[1]]),
                                         OpenMesh::VertexHandle(remap[t[2]])};
    const FaceCopies added = add_face_with_copies(mesh, v);
    if (!added.split) continue;
    ++report->nonmanifold_faces_split;
    for (int k = 0; k < 3; ++k) {
      if (!added.copies[k].is_valid()) continue;
      origin.resize(mesh.n_vertices(), -1);
      origin[added.copies[k].idx()] = origin[v[k].idx()];
      if (!(added.used & (1 << k))) ++spare_copies;
    }
  }
  // OpenMesh holds a vertex with several boundary fans (two sheets touching
  // at a point, a spine's end) without copies; the engine's rules assume one
  // fan, so such a vertex gets a copy per fan beyond the first, as twins.
  std::vector<std::array<int, 3>> corners(mesh.n_faces());
  for (const auto fh : mesh.faces()) {
    int k = 0;
    for (const auto fv : mesh.fv_range(fh)) corners[fh.idx()][k++] = fv.idx();
  }
  const std::size_t fan_copies = split_fans(mesh, &corners, &origin);
  if (report->nonmanifold_faces_split == 0 && fan_copies == 0) {
    if (source) *source = std::move(from);
    return mesh;
  }
  if (spare_copies == 0 && order.empty() && fan_copies == 0) {
    if (source) {
      source->resize(mesh.n_vertices());
      for (std::size_t v = 0; v < mesh.n_vertices(); ++v) (*source)[v] = from[origin[v]];
    }
    mark_twins(&mesh, origin);
    return mesh;
  }
  // Rebuild without the unused copies and with the faces in file order, each
  // with the corners (copies) it got: the same faces in the same order link
  // the same way, and in another order they almost always do (a face that
  // does not gets copies as above).
  TriMesh compact;
  const std::size_t all = mesh.n_vertices() + fan_copies;  // fan copies are numbered after the mesh's vertices
  compact.reserve(all - spare_copies, mesh.n_edges(), mesh.n_faces());
  std::vector<std::uint8_t> used(all, 0);
  for (const auto& c : corners)
    for (int v : c) used[v] = 1;
  std::vector<int> index(all, -1);
  for (std::size_t v = 0; v < all; ++v)
    if (used[v]) {
      const Vec3 p = mesh.point(OpenMesh::VertexHandle(static_cast<int>(v < mesh.n_vertices() ? v : origin[v])));
      index[v] = compact.add_vertex(p).idx();
    }
  std::vector<std::uint32_t> linked_as(mesh.n_faces());  // file face -> face of `mesh`
  for (std::uint32_t k = 0; k < linked_as.size(); ++k) linked_as[order.empty() ? k : order[k]] = k;
  std::vector<int> compact_source;  // origin (in `mesh`) of the rebuild's extra copies
  for (std::uint32_t f = 0; f < linked_as.size(); ++f) {
    OpenMesh::VertexHandle v[3];
    for (int k = 0; k < 3; ++k) v[k] = OpenMesh::VertexHandle(index[corners[linked_as[f]][k]]);
    if (add_face_quietly(compact, v[0], v[1], v[2]).is_valid()) continue;
    const FaceCopies added = add_face_with_copies(compact, v);
    for (int c = 0; c < 3; ++c)
      if (added.copies[c].is_valid()) {
        compact_source.resize(compact.n_vertices(), -1);
        compact_source[added.copies[c].idx()] = v[c].idx();
      }
  }
  // A group is named by its first live member (the file's vertex may have
  // lost all its faces to copies).
  std::vector<int> compact_origin(compact.n_vertices()), first_live(index.size(), -1);
  for (std::size_t i = 0; i < index.size(); ++i) {
    if (index[i] < 0) continue;
    int& first = first_live[origin[i]];
    if (first < 0) first = index[i];
    compact_origin[index[i]] = first;
  }
  std::vector<std::uint32_t> soup_of(compact.n_vertices(), 0);  // for `source`
  for (std::size_t i = 0; i < index.size(); ++i)
    if (index[i] >= 0) soup_of[index[i]] = from[origin[i]];
  for (std::size_t c = 0; c < compact_source.size(); ++c)
    if (compact_source[c] >= 0) {
      compact_origin[c] = compact_origin[compact_source[c]];
      soup_of[c] = soup_of[compact_source[c]];
    }
  if (compact_source.size() > 0) {  // copies the rebuild made for a failed attempt but did not use
    bool any = false;
    for (const auto vh : compact.vertices())
      if (compact.is_isolated(vh)) compact.delete_vertex(vh, false), any = true;
    if (any) {
      OpenMesh::VPropHandleT<int> keep;
      OpenMesh::VPropHandleT<std::uint32_t> keep_soup;
      compact.add_property(keep);
      compact.add_property(keep_soup);
      for (const auto vh : compact.vertices())
        compact.property(keep, vh) = compact_origin[vh.idx()], compact.property(keep_soup, vh) = soup_of[vh.idx()];
      compact.garbage_collection();
      compact_origin.assign(compact.n_vertices(), 0);
      soup_of.assign(compact.n_vertices(), 0);
      for (const auto vh : compact.vertices())
        compact_origin[vh.idx()] = compact.property(keep, vh), soup_of[vh.idx()] = compact.property(keep_soup, vh);
      compact.remove_property(keep);
      compact.remove_property(keep_soup);
    }
  }
  if (source) *source = std::move(soup_of);
  mark_twins(&compact, compact_origin);
  return compact;
}

void refine_positions(SoupImporter* soup, const Precheck& check) {
  if (check.positions.empty() || check.positions.size() != soup->points.size()) return;
  for (std::size_t i = 0; i < check.positions.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double ours = check.positions[i][c];
      const double theirs = soup->points[i][c];
      // OpenMesh parsed to float: ours, rounded to float, must be within one
      // float ulp of theirs (decimal->double->float may round differently
      // from decimal->float in the last bit).
      const float rounded = static_cast<float>(ours);
      if (rounded != static_cast<float>(theirs) &&
          std::nextafter(rounded, static_cast<float>(theirs)) != static_cast<float>(theirs))
        return;
    }
  for (std::size_t i = 0; i < check.positions.size(); ++i) soup->points[i] = check.positions[i];
}

}  // namespace meshsimp::io
