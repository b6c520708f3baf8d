// SPDX-License-Identifier: Apache-2.0
#include "partition/stream_stats.h"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <vector>

#include "mesh/bounding_box.h"
#include "mesh/errors.h"
#include "mesh/io/scan.h"
#include "partition/external_sort.h"
#include "partition/ply_stream.h"
#include "partition/scratch_files.h"
#include "storage/job_store.h"

namespace meshsimp {

namespace {

using scratch::ExternalSort;
using scratch::Reader;
using scratch::VertexCache;
using scratch::Writer;

struct Triangle {
  std::uint32_t v[3];
};

// A triangle's corner set and its index among the triangles: equal corner
// sets sort together, the first in file order first.
struct CornerSet {
  std::uint64_t a, b;  // a: smallest two corners, b: largest corner and triangle index
  bool operator<(const CornerSet& o) const { return a < o.a || (a == o.a && b < o.b); }
};

}  // namespace

StreamStats stream_stats(const std::string& path, const std::string& dir, const StreamStatsOptions& options) {
  if (::mkdir(dir.c_str(), 0777) != 0 && errno != EEXIST)
    throw OutputError(dir + ": cannot create directory: " + std::strerror(errno));
  struct Cleanup {
    std::string path;
    ~Cleanup() {
      remove_files_in(path);
      ::rmdir(path.c_str());
    }
  } cleanup{dir};
  const std::string vertices_path = dir + "/vertices.bin", triangles_path = dir + "/triangles.bin";
  StreamStats s;

  // Pass 1: positions and triangles to scratch files, corner sets to a sort.
  std::uint64_t triangles = 0, faces_read = 0;
  std::vector<std::uint64_t> used;  // one bit per file vertex
  {
    PlyStream ply(path);
    s.file_vertices = ply.vertex_count();
    if (s.file_vertices >= (1ull << 32) - 1) throw InputError(path + ": more than 2^32 - 2 vertices are not supported");
    ExternalSort<CornerSet> corner_sets(dir + "/corners", options.memory_bytes);
    Writer vertices(vertices_path, 4 << 20), tris(triangles_path);
    s.trailing_bytes_ignored = ply.read(
        [&](std::uint64_t i, const Vec3& p) {
          if ((i & 63) == 0) used.push_back(0);
          vertices.put(&p, sizeof p);
        },
        [&](std::uint64_t, const std::uint32_t* c, std::size_t n) {
          ++faces_read;
          if (n < 3) {
            ++s.degenerate_faces_dropped;
            return;
          }
          if (n > 3) ++s.polygons_triangulated;
          for (std::size_t k = 1; k + 1 < n; ++k) {
            const Triangle t{{c[0], c[k], c[k + 1]}};
            if (t.v[0] == t.v[1] || t.v[1] == t.v[2] || t.v[0] == t.v[2]) {
              ++s.degenerate_faces_dropped;
              continue;
            }
            if (triangles >= (1ull << 32)) throw InputError(path + ": more than 2^32 triangles are not supported");
            std::array<std::uint32_t, 3> sorted{t.v[0], t.v[1], t.v[2]};
            std::sort(sorted.begin(), sorted.end());
            corner_sets.add({(std::uint64_t(sorted[0]) << 32) | sorted[1], (std::uint64_t(sorted[2]) << 32) | triangles});
            for (std::uint32_t v : t.v) used[v >> 6] |= 1ull << (v & 63);
            tris.put(&t, sizeof t);
            ++triangles;
          }
        });
    vertices.close();
    tris.close();
    if (triangles == 0) {
      if (faces_read == 0)
        throw InputError(path + ": not a mesh file (no faces read; " + std::to_string(s.file_vertices) + " vertices)");
      throw InputError(path + ": no usable faces (all " + std::to_string(faces_read) + " faces are degenerate)");
    }
    // Duplicates: every corner set after the first of its group, marked in
    // a bit per triangle.
    Writer duplicates(dir + "/duplicates.bin");
    bool first = true;
    CornerSet previous{};
    corner_sets.for_each_sorted([&](const CornerSet& c) {
      if (!first && c.a == previous.a && (c.b >> 32) == (previous.b >> 32)) {
        const std::uint64_t index = c.b & 0xffffffffu;
        duplicates.put(&index, sizeof index);
        ++s.duplicate_faces_dropped;
      }
      previous = c;
      first = false;
    });
    duplicates.close();
  }
  std::vector<std::uint64_t> dropped((triangles + 63) / 64, 0);
  {
    Reader<std::uint64_t> reader(dir + "/duplicates.bin");
    std::vector<std::uint64_t> batch(1 << 16);
    for (std::size_t got; (got = reader.next(batch)) > 0;)
      for (std::size_t i = 0; i < got; ++i) dropped[batch[i] >> 6] |= 1ull << (batch[i] & 63);
  }
  std::remove((dir + "/duplicates.bin").c_str());

  // Pass 2: the box of the used vertices (a duplicate uses the vertices of
  // the triangle it repeats: the set is the kept triangles').
  BoundingBox box;
  {
    Reader<Vec3> reader(vertices_path);
    std::vector<Vec3> batch(1 << 16);
    std::uint64_t v = 0;
    for (std::size_t got; (got = reader.next(batch)) > 0;)
      for (std::size_t i = 0; i < got; ++i, ++v)
        if (used[v >> 6] >> (v & 63) & 1) {
          box.add(batch[i]);
          ++s.vertices;
        }
  }
  used = {};
  s.unreferenced_vertices_removed = s.file_vertices - s.vertices;
  io::check_extent(path, (box.hi - box.lo).max());  // the in-core reader's floor
  s.bbox_min = box.lo;
  s.bbox_max = box.hi;
  s.bbox_diagonal = box.diagonal();
  const double degenerate_area = degenerate_area_limit(s.bbox_diagonal);

  // Pass 3: the kept triangles in file order (the order read_mesh adds
  // them, so the area is summed the same way): area and edges.
  ExternalSort<std::uint64_t> edges(dir + "/edges", options.memory_bytes);
  {
    VertexCache cache(vertices_path, s.file_vertices, options.cache_bytes);
    Reader<Triangle> reader(triangles_path);
    std::vector<Triangle> batch(1 << 16);
    std::uint64_t t = 0;
    for (std::size_t got; (got = reader.next(batch)) > 0;)
      for (std::size_t i = 0; i < got; ++i, ++t) {
        if (dropped[t >> 6] >> (t & 63) & 1) continue;
        const std::uint32_t* v = batch[i].v;
        ++s.faces;
        // As compute_stats takes a face: from its halfedge, which OpenMesh's
        // add_face sets to the one from the last corner to the first.
        const Vec3 a = cache.get(v[2]), b = cache.get(v[0]), c = cache.get(v[1]);
        const double area = 0.5 * OpenMesh::cross(b - a, c - a).norm();
        s.area += area;
        if (!(area > degenerate_area)) ++s.degenerate_faces;
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t p = v[k], q = v[(k + 1) % 3];
          edges.add((std::uint64_t(std::min(p, q)) << 32) | std::max(p, q));
        }
      }
  }
  dropped = {};
  std::remove(triangles_path.c_str());
  std::remove(vertices_path.c_str());

  // Pass 4: the edges, each as many times as it has faces.
  std::uint64_t run = 0, previous = 0;
  auto close_run = [&] {
    if (run == 0) return;
    ++s.edges;
    if (run == 1) ++s.boundary_edges;
    if (run >= 3) ++s.nonmanifold_edges;
  };
  edges.for_each_sorted([&](std::uint64_t e) {
    if (run > 0 && e == previous) {
      ++run;
      return;
    }
    close_run();
    previous = e;
    run = 1;
  });
  close_run();
  return s;
}

}  // namespace meshsimp
