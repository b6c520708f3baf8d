// SPDX-License-Identifier: Apache-2.0
#include "audit/measure.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

#include "mesh/bounding_box.h"
#include "mesh/errors.h"

namespace meshsimp {

namespace {

// Sampling plan (Metro's composition, apps/metro/sampling.h in vcglib)
// -------------------------------------------------------------------
// For a budget of N samples on a surface of area S, V vertices and total
// edge length L:
//  * every vertex is one sample (when sample_vertices);
//  * with R = N - V left, the surface density is rho = R / S samples per unit
//    area, and edges get the matching linear density sqrt(rho): L * sqrt(rho)
//    edge samples (capped at R);
//  * faces get R - V - (edge samples), at least 0. The vertex count is taken
//    off twice because Metro does so (after edge sampling it subtracts its
//    running sample count, which still includes the vertices); on the coarse
//    side that is a few hundred samples, on the fine side it keeps our
//    vertex : edge : face proportions those of Metro.
// With one of edges / faces off, the other gets all of R.
//
// The edge density is what matters on coarse meshes: edge samples then stand
// for far more than their share of the area. The old plan (R split equally
// between edges and faces, MeshLab's Hausdorff filter with one SampleNum)
// put half the samples of a 397-vertex horse on its edges instead of Metro's
// 12% and read its B->A RMS 10.8% high.
//
// Edges get a count proportional to their length, faces to their area, by
// flooring the running prefix (sum of counts is exactly the budget). An edge
// with k samples gets them at j / (k + 1), j = 1..k: with its two vertices
// they make a uniform lattice along the edge, as in Metro and MeshLab (which
// matters: distances often peak at vertices, so placing edge samples nearer
// to them, e.g. at the midpoints of k pieces, raises the mean by ~1% on a
// scan, measured on the bunny against MeshLab). Face samples are one jittered
// point in each of k equal-area strata of the face (recursive longest-edge
// split), drawn from an RNG seeded by (seed, face index). Nothing depends on
// the thread count: work is cut into fixed chunks of elements, each chunk
// reduces its own samples in order, and chunks are combined in order.

constexpr std::size_t kVertexChunk = 1024, kEdgeChunk = 512, kFaceChunk = 256;

struct Partial {
  double sum = 0, sum2 = 0, max = 0;
  std::size_t count = 0;
  void add(double d2) {
    const double d = std::sqrt(d2);
    sum += d;
    sum2 += d2;
    if (d > max) max = d;
    ++count;
  }
  void merge(const Partial& o) {
    sum += o.sum;
    sum2 += o.sum2;
    max = std::max(max, o.max);
    count += o.count;
  }
};

// splitmix64: small, fast, and good enough for jittering inside strata.
struct Rng {
  std::uint64_t state;
  explicit Rng(std::uint64_t s) : state(s) {}
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

std::uint64_t face_seed(std::uint64_t seed, std::size_t face) {
  Rng r(seed * 0xD1B54A32D192ED03ull + face);
  r.next();
  return r.next();
}

// Distributes `budget` samples over elements with the given weights: counts[i]
// = floor(budget * prefix_i / total) - floor(budget * prefix_{i-1} / total), the
// last prefix pinned to budget. Returns offsets (size n + 1).
std::vector<std::size_t> distribute(const std::vector<double>& weights, std::size_t budget) {
  std::vector<std::size_t> offsets(weights.size() + 1, 0);
  double total = 0;
  for (double w : weights) total += w;
  if (!(total > 0) || budget == 0) return offsets;
  double prefix = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    prefix += weights[i];
    std::size_t x = i + 1 == weights.size()
                        ? budget
                        : static_cast<std::size_t>(std::floor(static_cast<double>(budget) * (prefix / total)));
    x = std::min(std::max(x, offsets[i]), budget);
    offsets[i + 1] = x;
  }
  return offsets;
}

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) { return 0.5 * OpenMesh::cross(b - a, c - a).norm(); }

// Emits k points, one jittered point in each of k equal-area strata of
// (v0, v1, v2), in a fixed order.
template <class Emit>
void stratified_points(std::size_t k, const Vec3& v0, const Vec3& v1, const Vec3& v2, Rng& rng, Emit& emit) {
  if (k == 0) return;
  if (k == 1) {
    const double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
    emit((1 - r1) * v0 + (r1 * (1 - r2)) * v1 + (r1 * r2) * v2);
    return;
  }
  const std::size_t s0 = k / 2, s1 = k - s0;
  const double w = static_cast<double>(s0) / static_cast<double>(k);
  const double l01 = (v1 - v0).sqrnorm(), l12 = (v2 - v1).sqrnorm(), l20 = (v0 - v2).sqrnorm();
  if (l01 >= l12 && l01 >= l20) {
    const Vec3 p = v0 + w * (v1 - v0);  // (v0, p, v2) holds s0 / k of the area
    stratified_points(s0, v0, p, v2, rng, emit);
    stratified_points(s1, p, v1, v2, rng, emit);
  } else if (l12 >= l20) {
    const Vec3 p = v1 + w * (v2 - v1);
    stratified_points(s0, v1, p, v0, rng, emit);
    stratified_points(s1, p, v2, v0, rng, emit);
  } else {
    const Vec3 p = v2 + w * (v0 - v2);
    stratified_points(s0, v2, p, v1, rng, emit);
    stratified_points(s1, p, v0, v1, rng, emit);
  }
}

// Queries consecutive (spatially close) samples of one chunk, each with the
// previous sample's closest point as an upper bound of its distance.
struct ChunkQuery {
  const SurfaceIndex& to;
  Partial& partial;
  bool have_previous = false;
  Vec3 previous{0, 0, 0};
  void operator()(const Vec3& p) {
    const double hint = have_previous ? (p - previous).norm() : std::numeric_limits<double>::infinity();
    const SurfacePoint hit = to.closest(p, hint);
    previous = hit.point;
    have_previous = true;
    partial.add(hit.distance2);
  }
};

class ProgressMeter {
 public:
  ProgressMeter(const std::function<void(double)>& callback, std::size_t total) : callback_(callback), total_(total) {}
  // From any thread; skipped when another report is being made.
  void advance(std::size_t n) {
    done_.fetch_add(n);
    if (!callback_ || total_ == 0) return;
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    const std::size_t done = done_.load();
    if (done <= reported_ || done >= total_) return;  // 1.0 comes from finish()
    reported_ = done;
    callback_(static_cast<double>(done) / static_cast<double>(total_));
  }
  // After the parallel work, from the calling thread.
  void finish() {
    if (callback_) callback_(1.0);
  }

 private:
  const std::function<void(double)>& callback_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  std::size_t reported_ = 0;  // guarded by mutex_
  std::mutex mutex_;
};

template <class Body>
void for_chunks(std::size_t chunks, std::vector<Partial>& partials, const Body& body) {
  partials.assign(chunks, Partial{});
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) body(c, partials[c]);
  });
}

}  // namespace

SampleBudget sample_budget(std::size_t samples, std::size_t vertices, double edge_length, double area,
                           const MeasureOptions& options) {
  SampleBudget b;
  b.vertices = options.sample_vertices ? vertices : 0;
  const std::size_t rest = samples > b.vertices ? samples - b.vertices : 0;
  if (options.sample_edges && options.sample_faces) {
    if (area > 0 && edge_length > 0) {
      const double per_length = std::sqrt(static_cast<double>(rest) / area);
      const double e = std::floor(edge_length * per_length);
      b.edges = e >= static_cast<double>(rest) ? rest : static_cast<std::size_t>(e);
    } else if (!(area > 0)) {
      b.edges = rest;  // nothing to sample on the faces
    }
    const std::size_t taken = b.vertices + b.edges;
    b.faces = rest > taken ? rest - taken : 0;
  } else if (options.sample_edges) {
    b.edges = rest;
  } else if (options.sample_faces) {
    b.faces = rest;
  }
  return b;
}

OneSidedDistance one_sided_distance(const TriMesh& from, const SurfaceIndex& to, std::size_t samples,
                                    const MeasureOptions& options) {
  if (to.triangle_count() == 0) throw OptionError("measure: the target surface has no faces");

  // Elements to sample, in index order.
  std::vector<TriMesh::VertexHandle> vertices;
  if (options.sample_vertices) {
    vertices.reserve(from.n_vertices());
    for (auto v : from.vertices()) vertices.push_back(v);
  }
  std::vector<TriMesh::EdgeHandle> edges;
  std::vector<double> edge_lengths;
  double total_length = 0;
  if (options.sample_edges) {
    edges.reserve(from.n_edges());
    edge_lengths.reserve(from.n_edges());
    for (auto e : from.edges()) {
      edges.push_back(e);
      edge_lengths.push_back(from.calc_edge_length(e));
      total_length += edge_lengths.back();
    }
  }
  std::vector<TriMesh::FaceHandle> faces;
  std::vector<double> face_areas;
  double area = 0;
  faces.reserve(from.n_faces());
  face_areas.reserve(from.n_faces());
  for (auto f : from.faces()) {
    auto h = f.halfedge();
    const double a = triangle_area(from.point(h.from()), from.point(h.to()), from.point(h.next().to()));
    faces.push_back(f);
    face_areas.push_back(a);
    area += a;
  }

  // Budget (see "Sampling plan" above).
  const SampleBudget budget = sample_budget(samples, vertices.size(), total_length, area, options);
  const std::size_t edge_budget = budget.edges, face_budget = budget.faces;
  const std::vector<std::size_t> edge_offsets = distribute(edge_lengths, edge_budget);
  const std::vector<std::size_t> face_offsets = distribute(face_areas, face_budget);
  const std::size_t edge_samples = edge_offsets.back(), face_samples = face_offsets.back();
  ProgressMeter meter(options.progress, vertices.size() + edge_samples + face_samples);

  // Vertices.
  std::vector<Partial> vertex_partials, edge_partials, face_partials;
  for_chunks((vertices.size() + kVertexChunk - 1) / kVertexChunk, vertex_partials, [&](std::size_t c, Partial& out) {
    ChunkQuery query{to, out};
    const std::size_t end = std::min(vertices.size(), (c + 1) * kVertexChunk);
    for (std::size_t i = c * kVertexChunk; i < end; ++i) query(from.point(vertices[i]));
    meter.advance(end - c * kVertexChunk);
  });

  // Edges: k interior points of the uniform lattice j / (k + 1).
  for_chunks(edge_samples ? (edges.size() + kEdgeChunk - 1) / kEdgeChunk : 0, edge_partials,
             [&](std::size_t c, Partial& out) {
               ChunkQuery query{to, out};
               const std::size_t end = std::min(edges.size(), (c + 1) * kEdgeChunk);
               for (std::size_t i = c * kEdgeChunk; i < end; ++i) {
                 const std::size_t k = edge_offsets[i + 1] - edge_offsets[i];
                 if (k == 0) continue;
                 const auto h = from.halfedge_handle(edges[i], 0);
                 const Vec3 a = from.point(from.from_vertex_handle(h)), b = from.point(from.to_vertex_handle(h));
                 for (std::size_t j = 0; j < k; ++j) {
                   const double t = static_cast<double>(j + 1) / static_cast<double>(k + 1);
                   query(a + t * (b - a));
                 }
               }
               meter.advance(edge_offsets[end] - edge_offsets[c * kEdgeChunk]);
             });

  // Faces: one jittered point per equal-area stratum.
  for_chunks(face_samples ? (faces.size() + kFaceChunk - 1) / kFaceChunk : 0, face_partials,
             [&](std::size_t c, Partial& out) {
               ChunkQuery query{to, out};
               const std::size_t end = std::min(faces.size(), (c + 1) * kFaceChunk);
               for (std::size_t i = c * kFaceChunk; i < end; ++i) {
                 const std::size_t k = face_offsets[i + 1] - face_offsets[i];
                 if (k == 0) continue;
                 auto h = from.halfedge_handle(faces[i]);
                 const Vec3 v0 = from.point(from.from_vertex_handle(h)), v1 = from.point(from.to_vertex_handle(h));
                 const Vec3 v2 = from.point(from.to_vertex_handle(from.next_halfedge_handle(h)));
                 Rng rng(face_seed(options.seed, static_cast<std::size_t>(faces[i].idx())));
                 stratified_points(k, v0, v1, v2, rng, query);
               }
               meter.advance(face_offsets[end] - face_offsets[c * kFaceChunk]);
             });

  meter.finish();

  Partial all, face_total;
  for (const Partial& p : vertex_partials) all.merge(p);
  for (const Partial& p : edge_partials) all.merge(p);
  for (const Partial& p : face_partials) face_total.merge(p);
  all.merge(face_total);

  OneSidedDistance result;
  result.samples = all.count;
  for (const Partial& p : vertex_partials) result.vertex_samples += p.count;
  for (const Partial& p : edge_partials) result.edge_samples += p.count;
  result.face_samples = face_total.count;
  result.area = area;
  if (all.count > 0) {
    const double n = static_cast<double>(all.count);
    result.max = all.max;
    result.mean = all.sum / n;
    result.rms = std::sqrt(all.sum2 / n);
  }
  // Each face sample stands for area / (face samples) of the surface.
  if (face_total.count > 0) result.area_integral2 = face_total.sum2 * (area / static_cast<double>(face_total.count));
  return result;
}

MeshDistance measure_distance(const TriMesh& a, const TriMesh& b, const MeasureOptions& options) {
  const SurfaceIndex index_a(a), index_b(b);
  const std::size_t samples =
      options.samples ? options.samples : 10 * std::max(index_a.triangle_count(), index_b.triangle_count());

  MeshDistance result;
  MeasureOptions half = options;
  if (options.progress) half.progress = [&options](double f) { options.progress(0.5 * f); };
  result.forward = one_sided_distance(a, index_b, samples, half);
  if (options.progress) half.progress = [&options](double f) { options.progress(0.5 + 0.5 * f); };
  result.backward = one_sided_distance(b, index_a, samples, half);

  result.hausdorff = std::max(result.forward.max, result.backward.max);
  result.rms = two_sided_rms(result.forward.rms, result.backward.rms);
  result.max_rms = std::max(result.forward.rms, result.backward.rms);
  result.mean = std::max(result.forward.mean, result.backward.mean);
  result.bbox_diagonal = bounding_box(a).diagonal();
  const double area = result.forward.area + result.backward.area;
  if (area > 0) result.quadratic_error = (result.forward.area_integral2 + result.backward.area_integral2) / area;
  return result;
}

std::vector<double> vertex_distances(const TriMesh& mesh, const SurfaceIndex& to) {
  if (to.triangle_count() == 0) throw OptionError("measure: the target surface has no faces");
  std::vector<double> distances(mesh.n_vertices(), 0.0);
  const std::size_t n = mesh.n_vertices();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const auto v = mesh.vertex_handle(static_cast<unsigned>(i));
      if (mesh.status(v).deleted()) continue;
      distances[i] = std::sqrt(to.closest(mesh.point(v)).distance2);
    }
  });
  return distances;
}

}  // namespace meshsimp
