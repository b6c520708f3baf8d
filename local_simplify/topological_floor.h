// SPDX-License-Identifier: Apache-2.0
// The fewest vertices a mesh can keep under collapses that keep its topology
// (the engine's: no hole closes, no component vanishes, no handle is cut),
// so a run that stops above its target can say how much of the gap the
// topology explains. Counted on the mesh as written (twin copies merged).
//
// Per edge-connected component that is a two-manifold surface, of genus g
// with b boundary loops:
//   b = 0: g = 0 needs 4 vertices (a tetrahedron); g > 0 needs
//          ceil((7 + sqrt(1 + 48 g)) / 2) (Heawood: a closed triangulated
//          surface's edges, 3 (V - chi), fit in V (V - 1) / 2 pairs)
//   b > 0: 3 per loop (loops of a manifold share no vertex), and at least
//          the closed bound minus b (cone every hole to a new vertex)
// A component with a non-manifold edge or vertex, or not oriented, has no
// genus: it gets 4 when closed, else 3 per boundary loop (a loop: a boundary
// curve with a cycle; two loops through one pinch count once), a lower
// bound only, so such components are counted apart.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace meshsimp {

struct TopologicalFloor {
  std::size_t components = 0;          // edge-connected
  std::size_t closed_components = 0;   // manifold, no boundary
  std::size_t boundary_loops = 0;
  std::size_t genus = 0;               // summed over the manifold components
  std::size_t nonmanifold_components = 0;
  std::size_t vertices = 0;            // the floor
};

// `faces`: triangles of vertex ids as written (ids need not be dense).
TopologicalFloor topological_floor(const std::vector<std::array<std::uint64_t, 3>>& faces);

// "1 component, 106 boundary loops, genus 0: at least 318 vertices", for
// messages.
std::string describe(const TopologicalFloor& floor);

}  // namespace meshsimp
