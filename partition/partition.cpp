// SPDX-License-Identifier: Apache-2.0
#include "partition/partition.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "mesh/bounding_box.h"
#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/ply_decoder.h"
#include "mesh/io/scan.h"
#include "mesh/io/writer.h"
#include "partition/external_sort.h"
#include "partition/ply_stream.h"
#include "partition/scratch_files.h"
#include "storage/job_store.h"

namespace meshsimp {

namespace {

using scratch::Reader;
using scratch::VertexCache;
using scratch::Writer;

struct FaceRecord {
  std::uint32_t v[3];
  float c[3];  // centroid; only compared with itself, so float is exact enough
};
static_assert(sizeof(FaceRecord) == 24, "packed face record");

struct RegionRecord {
  std::uint32_t v[3];
  std::uint32_t halo;  // 0 own face, 1 halo face
};

// ------------------------------------------------------------------ k-d tree

struct Node {
  double lo[3], hi[3];  // cell
  std::uint64_t count = 0;
  int axis = -1;  // split axis of an inner node; -1 = leaf
  double split = 0;
  int child[2] = {-1, -1};
  int region = -1;
  // Split search of a leaf with too many faces.
  bool searching = false;
  bool stuck = false;  // centroids cannot be separated along the chosen axis
  int search_axis = 0;
  double search_lo = 0, search_hi = 0;
  std::uint64_t target = 0;
};

constexpr int kBins = 4096;

class KdTree {
 public:
  std::vector<Node> nodes;

  int leaf_of(const float* c) const {
    int n = 0;
    while (nodes[n].axis >= 0) n = nodes[n].child[c[nodes[n].axis] < nodes[n].split ? 0 : 1];
    return n;
  }
  // Every leaf whose cell grown by h holds c.
  template <class F>
  void leaves_near(const float* c, double h, F&& visit, int n = 0) const {
    const Node& node = nodes[n];
    if (node.axis < 0) {
      for (int a = 0; a < 3; ++a)
        if (c[a] < node.lo[a] - h || c[a] > node.hi[a] + h) return;
      visit(n);
      return;
    }
    if (c[node.axis] - h < node.split) leaves_near(c, h, visit, node.child[0]);
    if (c[node.axis] + h >= node.split) leaves_near(c, h, visit, node.child[1]);
  }
};

std::uint64_t bit_count(const std::vector<std::uint64_t>& bits) {
  std::uint64_t n = 0;
  for (std::uint64_t w : bits) n += static_cast<std::uint64_t>(__builtin_popcountll(w));
  return n;
}

// Vertex label of a vertex used by faces of two or more regions (pass 3).
constexpr std::uint32_t kShared = 1u << 31;

void progress(const PartitionOptions& options, double fraction) {
  if (options.progress) options.progress(fraction);
}

// What pass 1 leaves for the others besides the scratch files.
struct ScratchInput {
  std::uint64_t vertices = 0, faces = 0;  // in the file / after dropping degenerate ones
  std::size_t extras = 0;                 // doubles per vertex in extras.bin (0: no file)
  std::uint64_t positions = 0;            // a cut mesh's distinct positions (what a ratio is of, as in core)
  float centroid_lo[3] = {1e30f, 1e30f, 1e30f}, centroid_hi[3] = {-1e30f, -1e30f, -1e30f};
};

// A referenced vertex's position and id, ordered by position, then id.
// `values`: a hash of its attribute values (0 without attributes), so only
// vertices with equal values are welded, as read_mesh's weld classes do.
struct PositionId {
  double p[3];
  std::uint64_t values;
  std::uint32_t id;
  bool operator<(const PositionId& o) const {
    return std::tie(p[0], p[1], p[2], values, id) < std::tie(o.p[0], o.p[1], o.p[2], o.values, o.id);
  }
};

// FNV-1a over the values' bits: equal values, equal hash (a collision would
// weld two differently valued vertices: 2^-64 per pair at one position).
std::uint64_t hash_values(const double* values, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, &values[i], sizeof bits);
    h = (h ^ bits) * 0x100000001b3ull;
  }
  return n == 0 ? 0 : h;
}

// Pass 1b (streamed PLY): the exact weld read_mesh does by default
// (ReadOptions: referenced vertices at the same position become the first of
// them in file order; an unwelded PLY was not simplified at all out of core,
// while in core and as OBJ/OFF/STL it was). The referenced positions are
// sorted with their ids (ExternalSort, bounded memory), each id gets the
// first id of its run, and faces.bin is rewritten with those corners; a face
// the weld leaves with a repeated corner is dropped as degenerate (and exact
// duplicates go in pass 4, as before). Unlike in core, vertices whose faces
// only touch at a point are welded too: the job keeps such a vertex as
// twins (the regions' soups copy it per fan). Memory: one 4-byte id per file
// vertex while it runs (as the region labels of pass 3), freed after.
void weld_streamed(const std::string& scratch_dir, const std::string& vertices_path, const std::string& faces_path,
                   const std::string& hashes_path, std::vector<std::uint64_t>& referenced, std::uint64_t nv,
                   std::uint64_t& nf, std::size_t memory, PartitionSummary& summary) {
  auto is_referenced = [&](std::uint64_t v) { return (referenced[v >> 6] >> (v & 63)) & 1; };
  std::vector<std::uint32_t> first(static_cast<std::size_t>(nv));
  for (std::uint64_t v = 0; v < nv; ++v) first[v] = static_cast<std::uint32_t>(v);
  {
    scratch::ExternalSort<PositionId> sorted(scratch_dir + "/weld", memory);
    Reader<Vec3> vertices(vertices_path);
    std::unique_ptr<Reader<std::uint64_t>> hashes;
    if (!hashes_path.empty()) hashes = std::make_unique<Reader<std::uint64_t>>(hashes_path);
    std::vector<Vec3> buffer(1 << 16);
    std::vector<std::uint64_t> hash_buffer(buffer.size(), 0);
    std::uint64_t v = 0;
    for (std::size_t n; (n = vertices.next(buffer)) > 0;) {
      if (hashes && hashes->next(hash_buffer) != n) throw OutputError(hashes_path + ": short scratch file");
      for (std::size_t k = 0; k < n; ++k, ++v)
        if (is_referenced(v))
          sorted.add({{buffer[k][0], buffer[k][1], buffer[k][2]}, hash_buffer[k], static_cast<std::uint32_t>(v)});
    }
    bool have = false;
    PositionId run{};
    sorted.for_each_sorted([&](const PositionId& r) {
      if (have && r.p[0] == run.p[0] && r.p[1] == run.p[1] && r.p[2] == run.p[2] && r.values == run.values) {
        first[r.id] = run.id;
        ++summary.vertices_welded;
        return;
      }
      run = r;
      have = true;
    });
  }
  if (summary.vertices_welded == 0) return;
  const std::string welded_path = faces_path + ".welded";
  {
    Reader<FaceRecord> faces(faces_path);
    Writer out(welded_path);
    std::vector<FaceRecord> buffer(1 << 14);
    std::fill(referenced.begin(), referenced.end(), 0);
    nf = 0;
    for (std::size_t n; (n = faces.next(buffer)) > 0;)
      for (std::size_t k = 0; k < n; ++k) {
        FaceRecord r = buffer[k];
        for (std::uint32_t& v : r.v) v = first[v];
        if (r.v[0] == r.v[1] || r.v[1] == r.v[2] || r.v[0] == r.v[2]) {
          ++summary.degenerate_faces_dropped;
          continue;
        }
        for (std::uint32_t v : r.v) referenced[v >> 6] |= 1ull << (v & 63);
        out.put(&r, sizeof r);
        ++nf;
      }
    out.close();
  }
  if (std::rename(welded_path.c_str(), faces_path.c_str()) != 0)
    throw OutputError(faces_path + ": cannot replace scratch file: " + std::strerror(errno));
}

// A mesh read by read_mesh: per live vertex (twins as one, as written) its
// attribute values, and for a cut mesh its position, whether that position
// has several copies, its chart (connected piece of the cut mesh) and
// material (-1: none), all as doubles (exact for 32-bit values), into
// extras.bin. Returns the doubles per vertex (0: nothing written).
std::size_t write_extras(const std::string& path, const io::LiveMesh& live, const MeshAttributes& a) {
  const std::size_t k = a.vertex.size(), record = k + (a.cut() ? 4 : 0);
  if (record == 0) return 0;
  const std::size_t n = live.vertices.size();
  std::vector<std::uint32_t> copies, chart;
  if (a.cut()) {
    std::unordered_map<std::uint32_t, std::uint32_t> count;
    for (std::size_t i = 0; i < n; ++i) ++count[a.position[live.vertices[i]]];
    for (std::size_t i = 0; i < n; ++i) copies.push_back(count[a.position[live.vertices[i]]]);
    std::vector<std::uint32_t> parent(n);
    for (std::uint32_t i = 0; i < n; ++i) parent[i] = i;
    const auto find = [&](std::uint32_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (const auto& t : live.faces)
      for (int c = 1; c < 3; ++c) {
        const std::uint32_t r0 = find(static_cast<std::uint32_t>(t[0])), r1 = find(static_cast<std::uint32_t>(t[c]));
        if (r0 != r1) parent[std::max(r0, r1)] = std::min(r0, r1);
      }
    chart.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) chart[i] = find(i);  // the piece's lowest vertex
  }
  Writer out(path);
  std::vector<double> r(record);
  for (std::size_t i = 0; i < n; ++i) {
    const int h = live.vertices[i];
    for (std::size_t j = 0; j < k; ++j) r[j] = a.vertex[j].values[h];
    if (a.cut()) {
      r[k] = a.position[h];
      r[k + 1] = copies[i] > 1;
      r[k + 2] = chart[i];
      r[k + 3] = a.material.empty() ? -1 : a.material[h];
    }
    out.put(r.data(), r.size() * sizeof(double));
  }
  out.close();
  return record;
}

// Pass 1: vertices and faces into the scratch files (faces as corner ids and
// float centroids); the summary's input counts, bounding box and mean edge.
ScratchInput write_scratch_input(const std::string& input, const std::string& vertices_path,
                                 const std::string& faces_path, const std::string& extras_path,
                                 const PartitionOptions& options, PartitionSummary& summary) {
  std::vector<std::uint64_t> referenced;
  double edge_sum = 0;
  BoundingBox box;
  ScratchInput in;
  float* clo = in.centroid_lo;
  float* chi = in.centroid_hi;
  std::uint64_t& nv = in.vertices;
  std::uint64_t& nf = in.faces;
  {
    Writer faces(faces_path);
    std::unique_ptr<VertexCache> cache;
    auto add_triangle = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, const Vec3& pa, const Vec3& pb,
                            const Vec3& pc) {
      if (a == b || b == c || a == c) {
        ++summary.degenerate_faces_dropped;
        return;
      }
      FaceRecord r{{a, b, c}, {}};
      const Vec3 centroid = (pa + pb + pc) / 3.0;
      for (int k = 0; k < 3; ++k) {
        r.c[k] = static_cast<float>(centroid[k]);
        clo[k] = std::min(clo[k], r.c[k]);
        chi[k] = std::max(chi[k], r.c[k]);
      }
      for (const Vec3* p : {&pa, &pb, &pc}) box.add(*p);
      edge_sum += ((pa - pb).norm() + (pb - pc).norm() + (pc - pa).norm()) / 3;
      for (std::uint32_t v : {a, b, c}) referenced[v >> 6] |= 1ull << (v & 63);
      faces.put(&r, sizeof r);
      ++nf;
    };
    // A PLY with per-corner texture coordinates is cut into wedges as it is
    // read, which read_mesh does (as for an OBJ).
    if (is_ply_path(input) && !ply_has_corner_texcoords(input)) {
      summary.streamed = true;
      PlyStream ply(input);
      std::vector<int> carried;
      summary.attributes = ply.attributes(&carried);
      in.extras = carried.size();
      std::unique_ptr<Writer> extras, hashes;
      std::vector<double> record(carried.size());
      if (in.extras > 0) {
        extras = std::make_unique<Writer>(extras_path);
        hashes = std::make_unique<Writer>(extras_path + ".hash");
      }
      nv = ply.vertex_count();
      if (nv >= (1ull << 32) - 1) throw InputError(input + ": more than 2^32 - 2 vertices are not supported");
      // Grown with the vertices read, not sized from the header: a
      // compressed file's count is only as good as its records.
      referenced.reserve(std::min<std::uint64_t>((nv + 63) / 64, 1 << 20));
      const std::uint64_t total = nv + ply.face_count();
      Writer vertices(vertices_path, 4 << 20);
      // Triangles wait in batches with their corners prefetched: the
      // positions are random reads in the cache, and waiting for each one
      // in turn took most of this pass. The batch is small enough that no
      // corner's block is evicted before its triangle is done (get()).
      struct Pending {
        std::uint32_t v[3];
        const Vec3* p[3];
      };
      std::vector<Pending> pending;
      std::size_t batch = 0;
      auto flush = [&] {
        for (const Pending& t : pending) add_triangle(t.v[0], t.v[1], t.v[2], *t.p[0], *t.p[1], *t.p[2]);
        pending.clear();
      };
      summary.trailing_bytes_ignored = ply.read(
          [&](std::uint64_t i, const Vec3& p) {
            if ((i & 63) == 0) referenced.push_back(0);
            vertices.put(&p, sizeof p);
            if ((i & 0xfffff) == 0) progress(options, 0.3 * static_cast<double>(i) / total);
          },
          [&](std::uint64_t i, const std::uint32_t* corners, std::size_t n) {
            if (!cache) {
              vertices.close();
              cache = std::make_unique<VertexCache>(vertices_path, nv, options.cache_bytes);
              batch = std::max<std::size_t>(1, std::min<std::size_t>(256, (cache->slots() - 1) / 3));
              pending.reserve(batch);
            }
            if (n < 3) {
              ++summary.degenerate_faces_dropped;
              return;
            }
            if (n > 3) ++summary.polygons_triangulated;
            for (std::size_t k = 1; k + 1 < n; ++k) {
              if (pending.size() == batch) flush();
              Pending t{{corners[0], corners[k], corners[k + 1]}, {}};
              for (int c = 0; c < 3; ++c) {
                t.p[c] = &cache->get(t.v[c]);
                __builtin_prefetch(t.p[c]);
              }
              pending.push_back(t);
            }
            if ((i & 0xfffff) == 0) progress(options, 0.3 * static_cast<double>(nv + i) / total);
          },
          !extras ? ply::ValuesFn() : ply::ValuesFn([&](std::uint64_t, const std::vector<double>& values) {
            for (std::size_t k = 0; k < carried.size(); ++k) record[k] = values[carried[k]];
            extras->put(record.data(), record.size() * sizeof(double));
            const std::uint64_t h = hash_values(record.data(), record.size());
            hashes->put(&h, sizeof h);
          }));
      flush();
      vertices.close();
      if (extras) extras->close(), hashes->close();
    } else {
      ReadReport report;
      MeshAttributes attributes;
      const TriMesh mesh = read_mesh(input, &report, &attributes);
      summary.polygons_triangulated = report.polygons_triangulated;
      summary.degenerate_faces_dropped = report.degenerate_faces_dropped;
      summary.duplicate_faces_dropped = report.duplicate_faces_dropped;
      summary.vertices_welded = report.vertices_welded;
      summary.trailing_bytes_ignored = report.trailing_bytes_ignored;
      // The reader's twins (the copies it cut a non-manifold vertex into,
      // mesh/twin_vertices.h) as one vertex each, as the in-core writer
      // writes them: the job then holds the surface connected, not slit.
      const io::LiveMesh live = io::live_elements(mesh);
      nv = live.vertices.size();
      referenced.assign((nv + 63) / 64, 0);
      std::vector<Vec3> point(nv);
      for (std::size_t i = 0; i < nv; ++i) point[i] = mesh.point(TriMesh::VertexHandle(live.vertices[i]));
      {
        Writer vertices(vertices_path, 4 << 20);
        for (const Vec3& p : point) vertices.put(&p, sizeof p);
        vertices.close();
      }
      in.extras = write_extras(extras_path, live, attributes);
      summary.cut = attributes.cut();
      if (summary.cut) {
        std::vector<std::uint32_t> p;
        for (const int v : live.vertices) p.push_back(attributes.position[v]);
        std::sort(p.begin(), p.end());
        in.positions = static_cast<std::uint64_t>(std::unique(p.begin(), p.end()) - p.begin());
      }
      summary.attributes = std::move(attributes);
      for (VertexProperty& p : summary.attributes.vertex) p.values = {};
      summary.attributes.position = {};
      summary.attributes.material = {};
      for (const auto& t : live.faces) {
        const std::uint32_t a = static_cast<std::uint32_t>(t[0]), b = static_cast<std::uint32_t>(t[1]),
                            c = static_cast<std::uint32_t>(t[2]);
        add_triangle(a, b, c, point[a], point[b], point[c]);
      }
    }
    faces.close();
  }
  if (summary.streamed)
    weld_streamed(std::filesystem::path(faces_path).parent_path().string(), vertices_path, faces_path,
                  in.extras > 0 ? extras_path + ".hash" : std::string(), referenced, nv, nf, options.cache_bytes,
                  summary);
  if (nf == 0) throw InputError(input + ": no usable faces (all faces are degenerate)");
  io::check_extent(input, (box.hi - box.lo).max());  // the in-core reader's floor, on the faces' corners
  summary.file_vertices = nv;
  // In core a cut mesh's copies of one position count once (twins).
  summary.input_vertices = summary.cut ? in.positions : bit_count(referenced);
  referenced = {};
  summary.bbox_diagonal = box.diagonal();
  summary.mean_edge = edge_sum / static_cast<double>(nf);
  progress(options, 0.3);
  return in;
}

// Pass 2: the k-d tree, by repeated histogram passes over faces.bin: every
// leaf over `limit` faces is split near its count's quantile along its
// longest axis.
KdTree build_kd_tree(const std::string& faces_path, const ScratchInput& in, std::size_t limit,
                     const PartitionOptions& options, PartitionSummary& summary) {
  const double effective = std::max(1.0, 0.99 * static_cast<double>(limit));
  KdTree tree;
  {
    Node root;
    for (int a = 0; a < 3; ++a) root.lo[a] = in.centroid_lo[a], root.hi[a] = in.centroid_hi[a];
    root.count = in.faces;
    tree.nodes.push_back(root);
  }
  std::vector<FaceRecord> batch(1 << 16);
  std::vector<std::uint64_t> counts;
  // Per searching node: its histogram (kBins counts at hist_of[n] * kBins)
  // and its count below the search range; -1 for the others.
  std::vector<int> hist_of;
  std::vector<std::uint64_t> histograms, below;
  for (;;) {
    // Start a search on every leaf over the limit; stop when there is none.
    bool any = false;
    for (std::size_t n = 0; n < tree.nodes.size(); ++n) {
      Node& node = tree.nodes[n];
      if (node.axis >= 0) continue;
      if (!node.searching && !node.stuck && node.count > limit) {
        int axis = 0;
        for (int a = 1; a < 3; ++a)
          if (node.hi[a] - node.lo[a] > node.hi[axis] - node.lo[axis]) axis = a;
        const std::uint64_t k = static_cast<std::uint64_t>(std::ceil(static_cast<double>(node.count) / effective));
        node.searching = true;
        node.search_axis = axis;
        node.search_lo = node.lo[axis];
        node.search_hi = node.hi[axis];
        node.target = static_cast<std::uint64_t>(
            std::llround(static_cast<double>(node.count) * static_cast<double>(std::max<std::uint64_t>(1, k / 2)) /
                         static_cast<double>(std::max<std::uint64_t>(2, k))));
      }
      if (node.searching) any = true;
    }
    if (!any) break;
    ++summary.tree_passes;
    hist_of.assign(tree.nodes.size(), -1);
    int searching = 0;
    for (std::size_t n = 0; n < tree.nodes.size(); ++n)
      if (tree.nodes[n].searching) hist_of[n] = searching++;
    histograms.assign(static_cast<std::size_t>(searching) * kBins, 0);
    below.assign(static_cast<std::size_t>(searching), 0);
    counts.assign(tree.nodes.size(), 0);
    Reader<FaceRecord> reader(faces_path);
    for (std::size_t got; (got = reader.next(batch)) > 0;)
      for (std::size_t i = 0; i < got; ++i) {
        const int leaf = tree.leaf_of(batch[i].c);
        ++counts[leaf];
        const Node& node = tree.nodes[leaf];
        if (!node.searching) continue;
        const double x = batch[i].c[node.search_axis];
        if (x < node.search_lo) {
          ++below[hist_of[leaf]];
        } else if (x <= node.search_hi) {
          const double width = node.search_hi - node.search_lo;
          int bin = width > 0 ? static_cast<int>((x - node.search_lo) / width * kBins) : 0;
          histograms[static_cast<std::size_t>(hist_of[leaf]) * kBins + std::min(kBins - 1, std::max(0, bin))]++;
        }
      }
    const std::size_t before = tree.nodes.size();
    for (std::size_t n = 0; n < before; ++n) {
      if (tree.nodes[n].axis < 0) tree.nodes[n].count = counts[n];
      if (!tree.nodes[n].searching) continue;
      Node node = tree.nodes[n];
      const std::uint64_t* h = histograms.data() + static_cast<std::size_t>(hist_of[n]) * kBins;
      const double width = node.search_hi - node.search_lo;
      std::uint64_t cum = below[hist_of[n]];
      int b = 0;
      while (b < kBins - 1 && cum + h[b] < node.target) cum += h[b++];
      const std::uint64_t at_lo = cum, at_hi = cum + h[b];
      const bool use_hi =
          (at_hi > node.target ? at_hi - node.target : 0) <= (node.target > at_lo ? node.target - at_lo : 0);
      const std::uint64_t left = use_hi ? at_hi : at_lo;
      const double error = std::fabs(static_cast<double>(left) - static_cast<double>(node.target));
      const double tolerance = std::max(1.0, 0.002 * static_cast<double>(node.count));
      const double bin_width = width / kBins;
      if (error > tolerance && bin_width > 1e-9 * std::max(1.0, std::fabs(node.search_lo)) && h[b] > 0) {
        // Refine inside the bin that holds the target.
        node.search_lo = node.search_lo + bin_width * b;
        node.search_hi = node.search_lo + bin_width;
        tree.nodes[n] = node;
        continue;
      }
      // Split at a bin edge. The edge is recomputed the same way faces were
      // binned only approximately, which is fine: the next pass recounts.
      double split = node.search_lo + bin_width * (use_hi ? b + 1 : b);
      if (left == 0 || left >= node.count) {
        // Cannot separate along this axis (all centroids equal there): give
        // up on this node rather than loop; it stays over the limit.
        node.searching = false;
        node.stuck = true;
        tree.nodes[n] = node;
        continue;
      }
      Node l = node, r = node;
      l.searching = r.searching = false;
      l.hi[node.search_axis] = split;
      r.lo[node.search_axis] = split;
      l.count = left;
      r.count = node.count - left;
      node.searching = false;
      node.axis = node.search_axis;
      node.split = split;
      node.child[0] = static_cast<int>(tree.nodes.size());
      node.child[1] = static_cast<int>(tree.nodes.size() + 1);
      tree.nodes[n] = node;
      tree.nodes.push_back(l);
      tree.nodes.push_back(r);
    }
    progress(options, 0.3 + 0.2 * std::min(1.0, summary.tree_passes / 16.0));
  }
  return tree;
}

// The regions: the tree's leaves in depth-first order (sets Node::region).
std::size_t number_regions(KdTree& tree) {
  std::vector<int> region_leaf;
  {
    std::vector<int> stack{0};
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      if (tree.nodes[n].axis < 0) {
        tree.nodes[n].region = static_cast<int>(region_leaf.size());
        region_leaf.push_back(n);
      } else {
        stack.push_back(tree.nodes[n].child[1]);
        stack.push_back(tree.nodes[n].child[0]);
      }
    }
  }
  return region_leaf.size();
}

// Pass 3: each face into its region's scratch file, and as a halo face into
// the other regions within `halo` of its centroid. Returns each vertex's
// label: its region + 1, or kShared when faces of two regions use it.
std::vector<std::uint32_t> assign_faces(const std::string& scratch, const std::string& faces_path,
                                        const ScratchInput& in, const KdTree& tree, std::size_t regions, double halo,
                                        const PartitionOptions& options, PartitionSummary& summary) {
  std::vector<std::uint32_t> label(in.vertices, 0);  // region + 1, or kShared
  {
    // One scratch file per region, opened lazily and kept open.
    std::vector<std::unique_ptr<Writer>> out(regions);
    auto writer = [&](int region) -> Writer& {
      if (!out[region])
        out[region] = std::make_unique<Writer>(scratch + "/region_" + std::to_string(region) + ".bin", 64 << 10);
      return *out[region];
    };
    std::vector<FaceRecord> batch(1 << 16);
    Reader<FaceRecord> reader(faces_path);
    std::uint64_t done = 0;
    for (std::size_t got; (got = reader.next(batch)) > 0;) {
      for (std::size_t i = 0; i < got; ++i) {
        const FaceRecord& f = batch[i];
        const int leaf = tree.leaf_of(f.c);
        const int region = tree.nodes[leaf].region;
        RegionRecord rec{{f.v[0], f.v[1], f.v[2]}, 0};
        writer(region).put(&rec, sizeof rec);
        for (std::uint32_t v : f.v) {
          std::uint32_t& l = label[v];
          if (l == 0)
            l = static_cast<std::uint32_t>(region) + 1;
          else if (l != static_cast<std::uint32_t>(region) + 1)
            l = kShared;
        }
        if (halo > 0) {
          rec.halo = 1;
          tree.leaves_near(f.c, halo, [&](int other) {
            if (other != leaf) writer(tree.nodes[other].region).put(&rec, sizeof rec);
          });
        }
      }
      done += got;
      progress(options, 0.5 + 0.2 * static_cast<double>(done) / static_cast<double>(in.faces));
    }
    for (auto& w : out)
      if (w) w->close();
  }
  for (std::uint32_t l : label) summary.boundary_vertices += l == kShared;
  return label;
}

// Sorts 64-bit keys by their upper 32 bits (least significant digit first,
// 11 bits a pass; the order among equal upper halves is not kept): a region's
// corners number their vertices in id order several times faster than
// std::sort and a binary search per corner did.
void sort_by_high_word(std::vector<std::uint64_t>& keys, std::vector<std::uint64_t>& scratch) {
  scratch.resize(keys.size());
  std::uint64_t lo = UINT64_MAX, hi = 0;
  for (std::uint64_t k : keys) lo = std::min(lo, k >> 32), hi = std::max(hi, k >> 32);
  for (int shift = 32; shift < 64; shift += 11) {
    if (keys.empty() || ((lo ^ hi) >> (shift - 32)) == 0) break;  // the digits left are equal in every key
    std::array<std::size_t, 2049> start{};
    for (std::uint64_t k : keys) ++start[((k >> shift) & 2047) + 1];
    for (std::size_t d = 1; d < start.size(); ++d) start[d] += start[d - 1];
    for (std::uint64_t k : keys) scratch[start[(k >> shift) & 2047]++] = k;
    keys.swap(scratch);
  }
}

// One region from its scratch records: exact duplicates dropped (the first
// kept), vertices renumbered in global id order with their roles.
// The buffers region_from_records reuses from one region to the next (fresh
// ones cost a page fault per 4 KiB, each region again).
struct RegionBuffers {
  struct Key {
    std::uint64_t a, b;  // a: smallest two corners, b: largest corner and record index
    bool operator<(const Key& o) const { return a < o.a || (a == o.a && b < o.b); }
  };
  std::vector<Key> keys;
  std::vector<std::uint8_t> keep;
  std::vector<std::uint64_t> corners, scratch;
};

// The region's vertices' records of extras.bin (write_extras, or a streamed
// PLY's values): `record` doubles per vertex, `cut` when the last 4 are the
// wedge fields.
void add_extras(int fd, const std::string& path, std::size_t record, bool cut, RegionData& region) {
  region.attributes.clear();
  region.position.clear();
  region.wedge.clear();
  region.chart.clear();
  region.material.clear();
  if (record == 0) return;
  const std::size_t k = record - (cut ? 4 : 0);
  std::vector<double> r(record);
  for (const std::uint64_t v : region.ids) {
    const std::size_t bytes = record * sizeof(double);
    if (::pread(fd, r.data(), bytes, static_cast<off_t>(v * bytes)) != static_cast<ssize_t>(bytes))
      throw OutputError(path + ": short scratch file");
    region.attributes.insert(region.attributes.end(), r.begin(), r.begin() + static_cast<std::ptrdiff_t>(k));
    if (cut) {
      region.position.push_back(static_cast<std::uint64_t>(r[k]));
      region.wedge.push_back(static_cast<std::uint8_t>(r[k + 1]));
      region.chart.push_back(static_cast<std::uint32_t>(r[k + 2]));
      region.material.push_back(r[k + 3] < 0 ? UINT32_MAX : static_cast<std::uint32_t>(r[k + 3]));
    }
  }
}

void region_from_records(const std::vector<RegionRecord>& records, const std::vector<std::uint32_t>& label,
                         VertexCache& cache, PartitionSummary& summary, RegionBuffers& buffers, RegionData& region) {
  // Drop exact duplicates (same corner set), keeping the first: sorted by
  // (corners sorted, record index).
  std::vector<RegionBuffers::Key>& keys = buffers.keys;
  keys.clear();
  for (std::size_t i = 0; i < records.size(); ++i) {
    std::array<std::uint32_t, 3> s{records[i].v[0], records[i].v[1], records[i].v[2]};
    std::sort(s.begin(), s.end());
    keys.push_back({(std::uint64_t(s[0]) << 32) | s[1], (std::uint64_t(s[2]) << 32) | i});
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint8_t>& keep = buffers.keep;
  keep.assign(records.size(), 1);
  std::size_t own = 0, halo = 0;
  for (std::size_t i = 1; i < keys.size(); ++i)
    if (keys[i].a == keys[i - 1].a && (keys[i].b >> 32) == (keys[i - 1].b >> 32)) {
      const std::size_t r = static_cast<std::size_t>(keys[i].b & 0xffffffffu);
      keep[r] = 0;
      if (records[r].halo == 0) ++summary.duplicate_faces_dropped;
    }
  for (std::size_t i = 0; i < records.size(); ++i)
    if (keep[i]) ++(records[i].halo ? halo : own);
  region.triangles.resize(3 * own);
  region.halo.resize(3 * halo);
  region.ids.clear();
  region.roles.clear();
  region.positions.clear();
  // Every kept corner as (global id, slot): slots [0, 3 own) are the own
  // faces' corners, the halo's follow.
  std::vector<std::uint64_t>& corners = buffers.corners;
  corners.clear();
  {
    std::uint64_t own_slot = 0, halo_slot = 3 * own;
    for (std::size_t i = 0; i < records.size(); ++i) {
      if (!keep[i]) continue;
      std::uint64_t& slot = records[i].halo ? halo_slot : own_slot;
      for (std::uint32_t v : records[i].v) corners.push_back((std::uint64_t(v) << 32) | slot++);
    }
  }
  sort_by_high_word(corners, buffers.scratch);
  const std::uint64_t own_corners = 3 * own;
  std::uint32_t local = 0;
  for (std::size_t k = 0; k < corners.size(); ++k) {
    const std::uint32_t v = static_cast<std::uint32_t>(corners[k] >> 32);
    const std::uint64_t slot = corners[k] & 0xffffffffu;
    if (k == 0 || v != region.ids.back()) {
      region.ids.push_back(v);
      region.roles.push_back(kHaloOnly);
      local = static_cast<std::uint32_t>(region.ids.size() - 1);
    }
    if (slot < own_corners) {
      region.triangles[slot] = local;
      region.roles[local] = label[v] == kShared ? kBoundary : kInterior;
    } else {
      region.halo[slot - own_corners] = local;
    }
  }
  region.positions.reserve(3 * region.ids.size());
  for (const std::uint64_t v : region.ids) {
    const Vec3& p = cache.get(v);
    region.positions.insert(region.positions.end(), {p[0], p[1], p[2]});
  }
}

// Pass 4: the region files of the job store.
void write_region_files(const std::string& dir, const std::string& scratch, const std::string& vertices_path,
                        const std::string& extras_path, std::size_t extras, std::size_t regions,
                        const std::vector<std::uint32_t>& label, const PartitionOptions& options,
                        PartitionSummary& summary) {
  VertexCache cache(vertices_path, label.size(), options.cache_bytes);
  struct Fd {
    int fd = -1;
    ~Fd() {
      if (fd >= 0) ::close(fd);
    }
  } extras_file;
  if (extras > 0 && (extras_file.fd = ::open(extras_path.c_str(), O_RDONLY | O_CLOEXEC)) < 0)
    throw OutputError(extras_path + ": cannot reopen scratch file: " + std::strerror(errno));
  summary.smallest_region = SIZE_MAX;
  std::vector<RegionRecord> records;
  RegionBuffers buffers;
  RegionData region;
  for (std::size_t r = 0; r < regions; ++r) {
    const std::string part = scratch + "/region_" + std::to_string(r) + ".bin";
    records.clear();
    {
      struct stat st {};
      if (::stat(part.c_str(), &st) == 0) {
        records.resize(static_cast<std::size_t>(st.st_size) / sizeof(RegionRecord));
        Reader<RegionRecord> reader(part);
        if (reader.next(records) != records.size()) throw OutputError(part + ": short scratch file");
      }
    }
    std::remove(part.c_str());
    region_from_records(records, label, cache, summary, buffers, region);
    add_extras(extras_file.fd, extras_path, extras, summary.cut, region);
    summary.halo_faces += region.halo.size() / 3;
    summary.largest_region = std::max(summary.largest_region, region.triangles.size() / 3);
    summary.smallest_region = std::min(summary.smallest_region, region.triangles.size() / 3);
    write_region(region_path(dir, r), region, options.job_key, r);
    progress(options, 0.7 + 0.3 * static_cast<double>(r + 1) / static_cast<double>(regions));
  }
}

}  // namespace

PartitionSummary partition_mesh(const std::string& input, const std::string& dir, const PartitionOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (options.region_faces == 0) throw OptionError("--region-faces must be at least 1");
  if (!(options.halo_width >= 0)) throw OptionError("halo width must be >= 0");
  PartitionSummary summary;
  const std::string scratch = dir + "/scratch";
  if (::mkdir(scratch.c_str(), 0777) != 0 && errno != EEXIST)
    throw OutputError(scratch + ": cannot create directory: " + std::strerror(errno));
  const std::string vertices_path = scratch + "/vertices.bin", faces_path = scratch + "/faces.bin",
                    extras_path = scratch + "/extras.bin";
  // Scratch files go whatever happens: after a full disk they would keep the
  // space the next attempt needs.
  struct ScratchCleanup {
    std::string path;
    ~ScratchCleanup() {
      remove_files_in(path);
      ::rmdir(path.c_str());
    }
  } cleanup{scratch};

  std::clock_t clock = std::clock();
  auto lap = [&clock](double& seconds) {
    const std::clock_t now = std::clock();
    seconds = static_cast<double>(now - clock) / CLOCKS_PER_SEC;
    clock = now;
  };
  const ScratchInput in = write_scratch_input(input, vertices_path, faces_path, extras_path, options, summary);
  lap(summary.cpu_seconds.read);
  KdTree tree = build_kd_tree(faces_path, in, options.region_faces, options, summary);
  const std::size_t regions = number_regions(tree);
  if (regions > 60000)
    throw OptionError("--region-faces " + std::to_string(options.region_faces) + " gives too many regions");
  lap(summary.cpu_seconds.tree);
  progress(options, 0.5);
  const std::vector<std::uint32_t> label =
      assign_faces(scratch, faces_path, in, tree, regions, options.halo_width * summary.mean_edge, options, summary);
  lap(summary.cpu_seconds.assign);
  write_region_files(dir, scratch, vertices_path, extras_path, in.extras, regions, label, options, summary);
  lap(summary.cpu_seconds.regions);
  summary.input_faces = in.faces - summary.duplicate_faces_dropped;
  summary.regions = regions;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace meshsimp
