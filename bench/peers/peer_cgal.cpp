// SPDX-License-Identifier: Apache-2.0
// peer_cgal_gh / peer_cgal_lt IN OUT TARGET_VERTICES
// CGAL 5.5 Surface_mesh_simplification::edge_collapse on a Surface_mesh with
//   PEER_CGAL_GH: GarlandHeckbert_plane_policies (classic Garland-Heckbert QEM)
//   PEER_CGAL_LT: LindstromTurk_cost + LindstromTurk_placement
// Everything else at CGAL's defaults. Input goes through CGAL's own
// PMP::IO::read_polygon_mesh (which repairs/orients the soup, merging
// duplicate points and dropping isolated ones). The stop predicate stops as
// soon as the live vertex count reaches TARGET_VERTICES (each collapse
// removes exactly one vertex), so CGAL hits the target exactly unless every
// remaining edge is blocked by its topology/placement checks.
#include "peer_common.h"

#include <CGAL/Polygon_mesh_processing/IO/polygon_mesh_io.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#if defined(PEER_CGAL_GH)
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_policies.h>
#elif defined(PEER_CGAL_LT)
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#else
#error "define PEER_CGAL_GH or PEER_CGAL_LT"
#endif

#include <iostream>

namespace SMS = CGAL::Surface_mesh_simplification;
namespace PMP = CGAL::Polygon_mesh_processing;
using Mesh = CGAL::Surface_mesh<peers::Point>;

namespace {

// Stop when the mesh has at most `target` live vertices.
struct Vertex_count_stop {
  const Mesh* mesh;
  std::size_t target;
  template <typename F, typename Profile>
  bool operator()(const F&, const Profile&, std::size_t, std::size_t) const {
    return mesh->number_of_vertices() <= target;
  }
};

}  // namespace

int main(int argc, char** argv) {
  const peers::Args a = peers::parse_args(argc, argv);
  Mesh mesh;
  if (!PMP::IO::read_polygon_mesh(a.in, mesh) || mesh.is_empty()) {
    std::cerr << "peer_cgal: cannot read a polygon mesh from " << a.in << "\n";
    return 1;
  }
  if (!CGAL::is_triangle_mesh(mesh)) PMP::triangulate_faces(mesh);
  // Isolated vertices cannot be collapsed; remove them so the count is honest.
  for (auto v : mesh.vertices())
    if (mesh.is_isolated(v)) mesh.remove_vertex(v);
  mesh.collect_garbage();

  Vertex_count_stop stop{&mesh, a.target};
  if (mesh.number_of_vertices() > a.target) {
#if defined(PEER_CGAL_GH)
    using GH = SMS::GarlandHeckbert_plane_policies<Mesh, peers::Kernel>;
    GH gh(mesh);
    SMS::edge_collapse(mesh, stop, CGAL::parameters::get_cost(gh.get_cost()).get_placement(gh.get_placement()));
#else
    SMS::edge_collapse(mesh, stop,
                       CGAL::parameters::get_cost(SMS::LindstromTurk_cost<Mesh>())
                           .get_placement(SMS::LindstromTurk_placement<Mesh>()));
#endif
  }
  mesh.collect_garbage();
  if (!CGAL::IO::write_polygon_mesh(a.out, mesh, CGAL::parameters::stream_precision(17))) {
    std::cerr << "peer_cgal: cannot write " << a.out << "\n";
    return 1;
  }
  return 0;
}
