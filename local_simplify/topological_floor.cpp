// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/topological_floor.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "mesh/union_find.h"

namespace meshsimp {

namespace {

// The fewest vertices of a closed triangulated surface of genus g.
std::size_t closed_floor(std::size_t genus) {
  if (genus == 0) return 4;
  return static_cast<std::size_t>(std::ceil((7 + std::sqrt(1.0 + 48.0 * static_cast<double>(genus))) / 2 - 1e-9));
}

struct EdgeUse {
  std::uint32_t faces = 0;
  std::uint32_t face[2] = {0, 0};
  bool forward[2] = {false, false};  // the face runs a -> b (a < b)
};

}  // namespace

TopologicalFloor topological_floor(const std::vector<std::array<std::uint64_t, 3>>& input) {
  // Dense vertex ids.
  std::unordered_map<std::uint64_t, std::uint32_t> dense;
  std::vector<std::array<std::uint32_t, 3>> faces(input.size());
  for (std::size_t f = 0; f < input.size(); ++f)
    for (int k = 0; k < 3; ++k)
      faces[f][k] = dense.emplace(input[f][k], static_cast<std::uint32_t>(dense.size())).first->second;
  const std::size_t n = dense.size();

  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(faces.size() * 2);
  UnionFind piece(n);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = faces[f][k], b = faces[f][(k + 1) % 3];
      piece.join(a, b);
      EdgeUse& e = edges[(std::uint64_t{std::min(a, b)} << 32) | std::max(a, b)];
      if (e.faces < 2) e.face[e.faces] = static_cast<std::uint32_t>(f), e.forward[e.faces] = a < b;
      ++e.faces;
    }

  // Per component: counts, and whether it is an oriented two-manifold.
  struct Component {
    std::size_t vertices = 0, edges = 0, faces = 0, loops = 0;
    bool manifold = true;
  };
  std::unordered_map<std::uint32_t, Component> components;
  for (std::uint32_t v = 0; v < n; ++v) ++components[piece.find(v)].vertices;
  for (const auto& f : faces) ++components[piece.find(f[0])].faces;
  // Corners (face * 3 + k) around one vertex joined across the manifold
  // edges: a vertex whose corners form more than one fan is non-manifold.
  UnionFind fan(faces.size() * 3);
  auto corner = [&](std::uint32_t f, std::uint32_t v) {
    for (std::uint32_t k = 0; k < 3; ++k)
      if (faces[f][k] == v) return f * 3 + k;
    return f * 3;
  };
  UnionFind rim(n);  // vertices joined along boundary edges: one set per loop
  std::vector<std::uint8_t> on_rim(n, 0);
  for (const auto& [key, e] : edges) {
    const std::uint32_t a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key);
    Component& c = components[piece.find(a)];
    ++c.edges;
    if (e.faces > 2 || (e.faces == 2 && e.forward[0] == e.forward[1])) {
      c.manifold = false;
    } else if (e.faces == 2) {
      fan.join(corner(e.face[0], a), corner(e.face[1], a));
      fan.join(corner(e.face[0], b), corner(e.face[1], b));
    } else {
      rim.join(a, b);
      on_rim[a] = on_rim[b] = 1;
    }
  }
  std::vector<std::uint32_t> first_fan(n, UINT32_MAX);
  for (std::uint32_t f = 0; f < faces.size(); ++f)
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t v = faces[f][k], root = fan.find(f * 3 + k);
      if (first_fan[v] == UINT32_MAX) first_fan[v] = root;
      else if (first_fan[v] != root) components[piece.find(v)].manifold = false;
    }
  // A boundary curve is a loop when it holds a cycle (edges >= vertices);
  // at a pinch two loops make one curve, counted once (a lower bound).
  std::vector<std::uint32_t> rim_vertices(n, 0), rim_edges(n, 0);
  for (std::uint32_t v = 0; v < n; ++v)
    if (on_rim[v]) ++rim_vertices[rim.find(v)];
  for (const auto& [key, e] : edges)
    if (e.faces == 1) ++rim_edges[rim.find(static_cast<std::uint32_t>(key >> 32))];
  for (std::uint32_t v = 0; v < n; ++v)
    if (on_rim[v] && rim.find(v) == v && rim_edges[v] >= rim_vertices[v]) ++components[piece.find(v)].loops;

  TopologicalFloor out;
  for (const auto& [root, c] : components) {
    ++out.components;
    const long long chi = static_cast<long long>(c.vertices) - static_cast<long long>(c.edges) +
                          static_cast<long long>(c.faces);
    const long long twice_genus = 2 - chi - static_cast<long long>(c.loops);
    out.boundary_loops += c.loops;
    if (!c.manifold || twice_genus < 0 || twice_genus % 2 != 0) {
      // No genus: a tetrahedron's 4 when closed, else 3 per boundary loop.
      ++out.nonmanifold_components;
      out.vertices += c.loops == 0 ? 4 : 3 * c.loops;
      continue;
    }
    const std::size_t genus = static_cast<std::size_t>(twice_genus / 2);
    out.genus += genus;
    if (c.loops == 0) {
      ++out.closed_components;
      out.vertices += closed_floor(genus);
    } else {
      const std::size_t capped = closed_floor(genus) > c.loops ? closed_floor(genus) - c.loops : 0;
      out.vertices += std::max({std::size_t{3}, 3 * c.loops, capped});
    }
  }
  return out;
}

std::string describe(const TopologicalFloor& floor) {
  auto count = [](std::size_t k, const char* one, const char* many) {
    return std::to_string(k) + " " + (k == 1 ? one : many);
  };
  std::string text = count(floor.components, "component", "components");
  if (floor.closed_components > 0) text += " (" + std::to_string(floor.closed_components) + " closed)";
  text += ", " + count(floor.boundary_loops, "boundary loop", "boundary loops");
  text += ", genus " + std::to_string(floor.genus);
  if (floor.nonmanifold_components > 0)
    text += " (" + std::to_string(floor.nonmanifold_components) + " not a manifold: " +
            (floor.nonmanifold_components == 1 ? "its" : "their") + " genus not counted)";
  return text + ": at least " + std::to_string(floor.vertices) + " vertices";
}

}  // namespace meshsimp
