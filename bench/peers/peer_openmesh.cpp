// SPDX-License-Identifier: Apache-2.0
// peer_openmesh IN OUT TARGET_VERTICES
// OpenMesh 9 Decimater as a typical user sets it up: ModQuadric as the
// priority module (no error bound) plus ModNormalFlipping (binary: forbids
// collapses that flip a face normal), decimate_to(TARGET_VERTICES), then
// garbage_collection. OpenMesh's own I/O; faces its half-edge builder rejects
// (non-manifold) are dropped by the reader, as for any OpenMesh user.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

struct Traits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using Mesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s IN OUT TARGET_VERTICES\n", argv[0]);
    return 2;
  }
  char* end = nullptr;
  const long long t = std::strtoll(argv[3], &end, 10);
  if (!end || *end || t < 3) {
    std::fprintf(stderr, "peer_openmesh: bad TARGET_VERTICES '%s'\n", argv[3]);
    return 2;
  }
  // OpenMesh logs every rejected face to omerr; keep stdout/stderr for errors only.
  omlog().disable();
  omout().disable();
  omerr().disable();

  Mesh mesh;
  OpenMesh::IO::Options ropt;
  if (!OpenMesh::IO::read_mesh(mesh, argv[1], ropt) || mesh.n_faces() == 0) {
    std::cerr << "peer_openmesh: cannot read " << argv[1] << "\n";
    return 1;
  }
  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_face_status();
  mesh.request_face_normals();
  mesh.update_face_normals();
  // Isolated vertices (unreferenced in the file, or left by rejected faces)
  // can never be collapsed: delete them so decimate_to counts real vertices.
  for (auto v : mesh.vertices())
    if (mesh.is_isolated(v)) mesh.delete_vertex(v, false);
  mesh.garbage_collection();

  using Decimater = OpenMesh::Decimater::DecimaterT<Mesh>;
  Decimater dec(mesh);
  OpenMesh::Decimater::ModQuadricT<Mesh>::Handle hq;
  OpenMesh::Decimater::ModNormalFlippingT<Mesh>::Handle hn;
  dec.add(hq);
  dec.add(hn);
  if (!dec.initialize()) {
    std::cerr << "peer_openmesh: decimater initialization failed\n";
    return 1;
  }
  dec.decimate_to(static_cast<size_t>(t));
  mesh.garbage_collection();

  OpenMesh::IO::Options wopt;
  const std::string out = argv[2];
  if (out.size() >= 4 && out.compare(out.size() - 4, 4, ".ply") == 0) wopt += OpenMesh::IO::Options::Binary;
  if (!OpenMesh::IO::write_mesh(mesh, out, wopt, 17)) {
    std::cerr << "peer_openmesh: cannot write " << out << "\n";
    return 1;
  }
  return 0;
}
