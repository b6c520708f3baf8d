// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for the collapse engine on tiny meshes. The bytes decode
// to a mesh (vertices on a coarse 1/8 lattice, so coplanar, coincident and
// degenerate configurations are common; faces as index triples), which goes
// through read_mesh (the repairs every real input gets) and is simplified
// with the metric and target the first bytes choose. Checked afterwards: no
// exception but OptionError, finite positions and estimate, triangles with
// three distinct corners, no deleted elements left, no new non-manifold
// vertices, the reported counts equal the mesh's.
//
// Layout: [0] metric (%3), bit 2: target faces instead of a ratio, bit 3: a
// max-error stop too, bit 4: one volume-placement iteration; [1] target;
// [2] vertex count - 3 (%30); then 3 signed bytes per vertex; then faces.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>

#include "local_simplify/simplify.h"
#include "mesh/twin_vertices.h"
#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "mesh/mesh_stats.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace meshsimp;
  if (size < 3) return 0;
  const int nv = 3 + data[2] % 30;
  std::size_t pos = 3;
  if (size < pos + 3 * static_cast<std::size_t>(nv) + 3) return 0;
  std::string off = "OFF\n";
  std::string body;
  for (int i = 0; i < nv; ++i, pos += 3)
    for (int c = 0; c < 3; ++c)
      body += std::to_string(static_cast<std::int8_t>(data[pos + c]) / 8.0) + (c == 2 ? "\n" : " ");
  std::size_t nf = 0;
  for (; pos + 3 <= size && nf < 64; pos += 3, ++nf)
    body += "3 " + std::to_string(data[pos] % nv) + " " + std::to_string(data[pos + 1] % nv) + " " +
            std::to_string(data[pos + 2] % nv) + "\n";
  off += std::to_string(nv) + " " + std::to_string(nf) + " 0\n" + body;

  static const std::string path = "/tmp/meshsimp_simplify_fuzz_" + std::to_string(::getpid()) + ".off";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  std::fwrite(off.data(), 1, off.size(), f);
  std::fclose(f);
  TriMesh mesh;
  try {
    mesh = read_mesh(path);
  } catch (const InputError&) {
    return 0;
  }
  const MeshStats before = compute_stats(mesh);

  SimplifyOptions options;
  options.metric = static_cast<Metric>(data[0] % 3);
  if (data[0] & 4)
    options.target_faces = 1 + data[1] % 16;
  else
    options.target_ratio = (1 + data[1] % 100) / 100.0;
  if (data[0] & 8) options.max_error = data[1] / 255.0;
  if (data[0] & 16) options.optimize_placement = 1;
  SimplifyResult result;
  try {
    result = simplify(mesh, options);
  } catch (const OptionError&) {
    return 0;  // e.g. a face target above the input's face count
  }

  if (!std::isfinite(result.estimated_rms) || result.estimated_rms < 0) std::abort();
  // Vertices count as written: each twin group (copies of one non-manifold
  // vertex, mesh/twin_vertices.h) once.
  std::size_t written = mesh.n_vertices();
  if (const auto twin = twin_property(mesh); twin.is_valid()) {
    std::set<std::uint32_t> groups;
    written = 0;
    for (const auto v : mesh.vertices()) {
      const std::uint32_t g = mesh.property(twin, v);
      if (g == kNoTwin || groups.insert(g).second) ++written;
    }
  }
  if (result.faces != mesh.n_faces() || result.vertices != written) std::abort();
  if (mesh.n_faces() == 0) std::abort();
  for (const auto v : mesh.all_vertices()) {
    if (mesh.status(v).deleted()) std::abort();
    const Vec3& p = mesh.point(v);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) std::abort();
  }
  for (const auto fh : mesh.all_faces()) {
    if (mesh.status(fh).deleted()) std::abort();
    int corners = 0, ids[3] = {-1, -1, -1};
    for (const auto fv : mesh.fv_range(fh)) {
      if (corners < 3) ids[corners] = fv.idx();
      ++corners;
    }
    if (corners != 3 || ids[0] == ids[1] || ids[1] == ids[2] || ids[0] == ids[2]) std::abort();
  }
  const MeshStats after = compute_stats(mesh);
  if (after.nonmanifold_vertices > before.nonmanifold_vertices) std::abort();
  return 0;
}
