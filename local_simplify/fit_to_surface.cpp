// SPDX-License-Identifier: Apache-2.0
// The fitting pass of fit_to_surface.h, top to bottom: gather samples with
// their closest points (parallel, read-only), assemble the normal equations
// (sequential, fixed order), solve, keep only valid moves.
#include "local_simplify/fit_to_surface.h"

#include <tbb/parallel_for.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "distance/face_orientation.h"
#include "distance/point_triangle.h"
#include "distance/surface_index.h"
#include "local_simplify/face_lattice.h"
#include "mesh/bounding_box.h"
#include "mesh/errors.h"

namespace meshsimp {

namespace {

using VH = TriMesh::VertexHandle;
using FH = TriMesh::FaceHandle;

// One sample tied to a face of the simplified mesh: the point sum_i b_i v_i
// should coincide with `target`.
struct Sample {
  std::uint32_t face;
  std::array<std::uint32_t, 3> vertex;
  std::array<double, 3> bary;
  Vec3 target;
  double weight;
  Vec3 normal;  // unit; the residual along it weighs fully, across it by kTangentialWeight
  // The quartic term's model (see reweight): the residual along `normal`
  // weighs normal_boost times more, and the solve aims at removing the
  // fraction `pull` of it. Both 1 without the quartic term.
  double normal_boost = 1, pull = 1;
};

// One refresh's samples, forward then reverse: every sum over them runs in
// that order. Held apart so a refresh never copies them into one array.
struct SampleSet {
  std::vector<Sample> forward, reverse;
  std::size_t size() const { return forward.size() + reverse.size(); }
  const Sample& operator[](std::size_t i) const {
    return i < forward.size() ? forward[i] : reverse[i - forward.size()];
  }
  template <class Visit>
  void for_each(Visit visit) const {
    for (const Sample& s : forward) visit(s);
    for (const Sample& s : reverse) visit(s);
  }
  template <class Visit>
  void for_each(Visit visit) {
    for (Sample& s : forward) visit(s);
    for (Sample& s : reverse) visit(s);
  }
};

std::array<std::uint32_t, 3> face_vertices(const TriMesh& mesh, FH f) {
  std::array<std::uint32_t, 3> v{};
  int k = 0;
  for (VH h : mesh.fv_range(f)) v[k++] = static_cast<std::uint32_t>(h.idx());
  return v;
}

// Barycentric coordinates of q, a point of triangle (a, b, c), clamped to the
// triangle so rounding cannot push a weight below zero.
std::array<double, 3> barycentric(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e0 = b - a, e1 = c - a, d = q - a;
  const double d00 = OpenMesh::dot(e0, e0), d01 = OpenMesh::dot(e0, e1), d11 = OpenMesh::dot(e1, e1);
  const double d20 = OpenMesh::dot(d, e0), d21 = OpenMesh::dot(d, e1);
  const double den = d00 * d11 - d01 * d01;
  if (!(den > 0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
  double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  v = std::clamp(v, 0.0, 1.0);
  w = std::clamp(w, 0.0, 1.0 - v);
  return {1 - v - w, v, w};
}

// The direction in which the distance from `from` to its closest point `to`
// grows: along the surface normal when the closest point is inside a
// triangle, across the edge or vertex otherwise (a boundary rim, a crease),
// where the triangle's normal would let the point slide freely away. A
// distance below `tiny` has no direction of its own (a point on the surface:
// its difference is rounding noise), so it takes the normal.
Vec3 distance_direction(const Vec3& from, const Vec3& to, const Vec3& triangle_normal, double tiny) {
  const Vec3 d = from - to;
  const double len = d.norm();
  if (len > tiny && std::abs(OpenMesh::dot(d, triangle_normal)) < 0.999 * len) return d / len;
  return triangle_normal;
}

std::vector<Vec3> positions(const TriMesh& mesh) {
  std::vector<Vec3> x(mesh.n_vertices());
  for (VH v : mesh.vertices()) x[v.idx()] = mesh.point(v);
  return x;
}

// Forward samples: the lattice points of every face, each with its closest
// original point; weight = face area x quadrature weight. Corners and the
// points inside an edge are shared by the faces around them: each is queried
// once (the same point bit for bit from either face, as the lattice weights
// are i/n on both sides, so the answer is the same too).
void forward_samples(const TriMesh& mesh, const SurfaceIndex& original, const FaceLattice& lattice, double tiny,
                     const std::vector<Sample>& previous, std::vector<Sample>& out, std::vector<SurfacePoint>& at_edge) {
  const std::size_t per_face = lattice.weight.size();
  const int n = 1 << lattice.level;
  // `previous` may hold an earlier refresh's samples of this same mesh (the
  // connectivity is fixed during a pass): each one's
  // closest point, a point of the original, bounds the distance of the same
  // sample now, which has moved by a step. The answers do not depend on the
  // bounds.
  const bool have_previous = previous.size() == mesh.n_faces() * per_face;
  out.resize(mesh.n_faces() * per_face);
  std::vector<double> vertex_hint(mesh.n_vertices(), std::numeric_limits<double>::infinity());
  if (have_previous) {
    for (std::size_t fi = 0; fi < mesh.n_faces(); ++fi)
      for (std::size_t i = 0; i < per_face; ++i)
        if (lattice.corner[i] >= 0) {
          const Sample& s = previous[fi * per_face + i];
          const std::uint32_t v = s.vertex[lattice.corner[i]];
          vertex_hint[v] = std::min(vertex_hint[v], (mesh.point(VH(static_cast<int>(v))) - s.target).norm());
        }
  }
  // Each vertex is a corner sample of all its faces: queried once, and its
  // distance bounds every sample of those faces.
  std::vector<SurfacePoint> at_vertex(mesh.n_vertices());
  tbb::parallel_for(std::size_t(0), mesh.n_vertices(), [&](std::size_t i) {
    at_vertex[i] = original.closest(mesh.point(VH(static_cast<int>(i))), vertex_hint[i]);
  });
  // The inner points of every edge, s = 1 .. n - 1 steps from halfedge 0's
  // tail; `at_edge` holds the previous refresh's, whose closest points bound
  // the new distances.
  const std::size_t inner = static_cast<std::size_t>(n - 1);
  const bool have_edges = at_edge.size() == mesh.n_edges() * inner;
  at_edge.resize(mesh.n_edges() * inner);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, mesh.n_edges(), 64), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t ei = r.begin(); ei != r.end(); ++ei) {
          const auto h = mesh.halfedge_handle(TriMesh::EdgeHandle(static_cast<int>(ei)), 0);
          const VH va = mesh.from_vertex_handle(h), vb = mesh.to_vertex_handle(h);
          const Vec3 &a = mesh.point(va), &b = mesh.point(vb);
          const double da = std::sqrt(at_vertex[va.idx()].distance2), db = std::sqrt(at_vertex[vb.idx()].distance2);
          Vec3 sibling(0, 0, 0);
          for (std::size_t k = 0; k < inner; ++k) {
            const int step = static_cast<int>(k) + 1;
            const Vec3 p = double(n - step) / n * a + double(step) / n * b;
            double hint = std::min((p - a).norm() + da, (p - b).norm() + db);
            if (k > 0) hint = std::min(hint, (p - sibling).norm());
            SurfacePoint& slot = at_edge[ei * inner + k];
            if (have_edges) hint = std::min(hint, (p - slot.point).norm());
            slot = original.closest(p, hint);
            sibling = slot.point;
          }
        }
      });
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, mesh.n_faces(), 64), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t fi = r.begin(); fi != r.end(); ++fi) {
          const FH f(static_cast<int>(fi));
          const auto v = face_vertices(mesh, f);
          const Vec3 &a = mesh.point(VH(v[0])), &b = mesh.point(VH(v[1])), &c = mesh.point(VH(v[2]));
          const double area = 0.5 * OpenMesh::cross(b - a, c - a).norm();
          const std::array<const SurfacePoint*, 3> corner{&at_vertex[v[0]], &at_vertex[v[1]], &at_vertex[v[2]]};
          const std::array<const Vec3*, 3> x{&a, &b, &c};
          // Side k runs from corner k to corner k + 1: its edge, and whether
          // the edge's halfedge 0 runs the other way.
          std::array<std::size_t, 3> side_edge{};
          std::array<bool, 3> side_reversed{};
          for (int k = 0; k < 3; ++k) {
            const auto h = mesh.find_halfedge(VH(v[k]), VH(v[(k + 1) % 3]));
            const auto e = mesh.edge_handle(h);
            side_edge[k] = static_cast<std::size_t>(e.idx());
            side_reversed[k] = h != mesh.halfedge_handle(e, 0);
          }
          Vec3 sibling(0, 0, 0);  // the closest point of the face's previous sample
          bool have_sibling = false;
          for (std::size_t i = 0; i < per_face; ++i) {
            const auto& w = lattice.barycentric[i];
            const Vec3 p = w[0] * a + w[1] * b + w[2] * c;
            // Side k holds the points without corner k + 2.
            const int k = lattice.corner[i] >= 0 ? -1 : w[2] == 0 ? 0 : w[0] == 0 ? 1 : w[1] == 0 ? 2 : -1;
            SurfacePoint q;
            if (lattice.corner[i] >= 0) {
              q = *corner[lattice.corner[i]];
            } else if (k >= 0) {
              const int step = static_cast<int>(std::lround(w[(k + 1) % 3] * n));
              q = at_edge[side_edge[k] * inner + static_cast<std::size_t>(side_reversed[k] ? n - 1 - step : step - 1)];
            } else {
              // The corners' and the previous sample's closest points bound this one's distance.
              double hint = have_sibling ? (p - sibling).norm() : std::numeric_limits<double>::infinity();
              for (int j = 0; j < 3; ++j) hint = std::min(hint, (p - *x[j]).norm() + std::sqrt(corner[j]->distance2));
              if (have_previous) hint = std::min(hint, (p - previous[fi * per_face + i].target).norm());
              q = original.closest(p, hint);
            }
            sibling = q.point;
            have_sibling = true;
            out[fi * per_face + i] = Sample{static_cast<std::uint32_t>(fi),
                                            v,
                                            w,
                                            q.point,
                                            area * lattice.weight[i],
                                            distance_direction(p, q.point, original.unit_normal(q.triangle), tiny)};
          }
        }
      });
}

// Reverse samples: each original point's closest point on the current mesh,
// as a face and barycentric coordinates; the point itself is the target.
void reverse_samples(const TriMesh& mesh, const std::vector<Vec3>& points, const std::vector<double>& weights,
                     double tiny, const std::vector<Sample>& previous, std::vector<Sample>& out) {
  const SurfaceIndex current(mesh, IndexBuild::rebuilt_often);  // face-index order: triangle t is face t
  // `previous` may hold an earlier refresh's samples of this same mesh: a
  // sample's old face, where it is now, bounds its distance.
  const bool have_previous = previous.size() == points.size();
  out.resize(points.size());
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, points.size(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          double hint = std::numeric_limits<double>::infinity();
          if (have_previous) {
            const auto& v = previous[i].vertex;
            hint = std::sqrt(closest_point_on_triangle(points[i], mesh.point(VH(v[0])), mesh.point(VH(v[1])),
                                                       mesh.point(VH(v[2])))
                                 .distance2);
          }
          const SurfacePoint q = current.closest(points[i], hint);
          const FH f(static_cast<int>(q.triangle));
          const auto v = face_vertices(mesh, f);
          const auto b = barycentric(q.point, mesh.point(VH(v[0])), mesh.point(VH(v[1])), mesh.point(VH(v[2])));
          out[i] = Sample{q.triangle, v,
                          b,          points[i],
                          weights[i], distance_direction(q.point, points[i], current.unit_normal(q.triangle), tiny)};
        }
      });
}

// The squared distances (point to point) of the samples, with their weights.
double distance2(const Sample& s, const std::vector<Vec3>& x) {
  const Vec3 p = s.bary[0] * x[s.vertex[0]] + s.bary[1] * x[s.vertex[1]] + s.bary[2] * x[s.vertex[2]];
  return (p - s.target).sqrnorm();
}

// The pass's energy without the spring term: sum of w (d^2 + quartic d^4).
double energy(const SampleSet& samples, const std::vector<Vec3>& x, double quartic) {
  double e = 0;
  samples.for_each([&](const Sample& s) {
    const double d2 = distance2(s, x);
    e += s.weight * (d2 + quartic * d2 * d2);
  });
  return e;
}

// The quartic term's coefficient: options.quartic_weight over the weighted
// mean squared distance at the pass's start, so the weight is scale-free
// (a sample at the mean distance gains that fraction of its weight).
double quartic_coefficient(const SampleSet& samples, const std::vector<Vec3>& x, double quartic_weight) {
  if (!(quartic_weight > 0)) return 0;
  double w = 0, wd2 = 0;
  samples.for_each([&](const Sample& s) { w += s.weight, wd2 += s.weight * distance2(s, x); });
  return wd2 > 0 ? quartic_weight * w / wd2 : 0;
}

// The solve is quadratic: at the current distances, w (d^2 + q d^4) is
// replaced by a quadratic with the same gradient, weight w (1 + 2 q d^2),
// and along the residual the curvature w (1 + kQuarticCurvature q d^2).
// d^4's own second derivative there is 12 d^2 (Newton: 6); 2 is plain
// reweighting (IRLS), which underestimates it and overshoots: bunny at 10%,
// every other full step raised the energy and was taken back, each costing
// a refresh. Newton's shorter steps lose where the closest points move with
// the step (fandisk at 10%, CAD creases: RMS +3.8%). Measured over 21 cells
// (bunny, horse, fandisk, featuretype, kitten, bones, beethoven at 10, 2
// and 1%), 4 against 2: 298 refreshes instead of 462, two-sided RMS
// geomean -1.1% (worst +4.6%, bones at 2%), Hausdorff -1.6% (worst +12%,
// bones at 2%).
constexpr double kQuarticCurvature = 4;
void reweight(SampleSet& samples, const std::vector<Vec3>& x, double quartic) {
  if (quartic == 0) return;
  samples.for_each([&](Sample& s) {
    const double d2 = distance2(s, x), gradient = 1 + 2 * quartic * d2,
                 curvature = 1 + kQuarticCurvature * quartic * d2;
    s.weight *= gradient;
    s.normal_boost = curvature / gradient;
    s.pull = gradient / curvature;
  });
}

// The factorisation kept across the solves of one pass: the connectivity is
// fixed, so the matrix pattern mostly repeats and its fill-reducing ordering
// (a third of a solve) is computed again only when the pattern changed.
struct Factorisation {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  Eigen::SparseMatrix<double> pattern;  // the matrix the ordering was computed for
  bool analysed = false;

  bool same_pattern(const Eigen::SparseMatrix<double>& a) const {
    if (!analysed || a.rows() != pattern.rows() || a.nonZeros() != pattern.nonZeros()) return false;
    return std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1, pattern.outerIndexPtr()) &&
           std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), pattern.innerIndexPtr());
  }
  void factorise(const Eigen::SparseMatrix<double>& a) {
    if (!same_pattern(a)) ldlt.analyzePattern(a), pattern = a, analysed = true;
    ldlt.factorize(a);
  }
};

// Solves min_V sum_s w_s r_s^T (n n^T + t I) r_s + k sum_edges |v_i - v_j|^2,
// r_s = sum_i b_i v_i - target_s, over the free vertices (3 unknowns each),
// the frozen ones held at x. Returns the new positions.
std::vector<Vec3> solve(const TriMesh& mesh, const SampleSet& samples, const std::vector<Vec3>& x,
                        const std::vector<std::uint8_t>& frozen, double relative_spring, double tangential_weight,
                        Factorisation& factorisation) {
  const std::size_t n = mesh.n_vertices();
  std::vector<int> unknown(n, -1);
  int m = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (frozen.empty() || !frozen[i]) unknown[i] = m++;
  std::vector<Vec3> result = x;
  if (m == 0) return result;

  double total_weight = 0;
  samples.for_each([&](const Sample& s) { total_weight += s.weight; });
  const double spring = relative_spring * total_weight / static_cast<double>(n);
  const double tw = tangential_weight;

  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(3 * m);
  // Adds the 9x9 block H and gradient part g of w * r^T M r over the three
  // corners vi (r = sum_k b_k v_k - target, rows 3k..3k+2 for corner k): the
  // samples of one face are summed first, so the matrix gets one block per
  // face instead of one per sample.
  using Block = Eigen::Matrix<double, 9, 9>;
  using Column = Eigen::Matrix<double, 9, 1>;
  auto add_sample = [](Block& H, Column& g, const std::array<double, 3>& b, const Vec3& target, double w,
                       const double(&M)[3][3]) {
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) H(3 * j + r, 3 * k + c) += w * b[j] * b[k] * M[r][c];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) g(3 * j + r) += w * b[j] * M[r][c] * target[c];
    }
  };
  // Minimising v^T H v - 2 g^T v over the free corners, frozen ones moved to the right.
  auto emit = [&](const std::array<std::uint32_t, 3>& vi, int count, const Block& H, const Column& g) {
    for (int j = 0; j < count; ++j) {
      const int row = unknown[vi[j]];
      if (row < 0) continue;
      for (int r = 0; r < 3; ++r) {
        double right = g(3 * j + r);
        for (int k = 0; k < count; ++k) {
          const int col = unknown[vi[k]];
          for (int c = 0; c < 3; ++c) {
            const double h = H(3 * j + r, 3 * k + c);
            if (h == 0) continue;
            if (col < 0)
              right -= h * x[vi[k]][c];
            else if (3 * row + r >= 3 * col + c)  // SimplicialLDLT reads the lower triangle only
              triplets.emplace_back(3 * row + r, 3 * col + c, h);
          }
        }
        rhs(3 * row + r) += right;
      }
    }
  };
  // Each face sums its samples in their order in `samples`, the faces in
  // parallel: a counting sort by face keeps that order.
  const std::size_t faces = mesh.n_faces();
  std::vector<std::uint32_t> first(faces + 1, 0), order(samples.size());
  samples.for_each([&](const Sample& s) { ++first[s.face + 1]; });
  for (std::size_t f = 0; f < faces; ++f) first[f + 1] += first[f];
  {
    std::vector<std::uint32_t> next(first.begin(), first.end() - 1);
    for (std::size_t i = 0; i < samples.size(); ++i) order[next[samples[i].face]++] = static_cast<std::uint32_t>(i);
  }
  std::vector<Block> face_h(faces, Block::Zero());
  std::vector<Column> face_g(faces, Column::Zero());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces, 64), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f)
      for (std::uint32_t k = first[f]; k < first[f + 1]; ++k) {
        const Sample& s = samples[order[k]];
        double M[3][3];
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) M[i][j] = s.normal_boost * s.normal[i] * s.normal[j] + (i == j ? tw : 0.0);
        if (s.pull == 1) {
          add_sample(face_h[f], face_g[f], s.bary, s.target, s.weight, M);
        } else {  // the model's minimum: the fraction `pull` of the way to the target
          const Vec3 p = s.bary[0] * x[s.vertex[0]] + s.bary[1] * x[s.vertex[1]] + s.bary[2] * x[s.vertex[2]];
          add_sample(face_h[f], face_g[f], s.bary, p + s.pull * (s.target - p), s.weight, M);
        }
      }
  });
  triplets.reserve(mesh.n_faces() * 81 + mesh.n_edges() * 12 + 3 * n);
  for (FH f : mesh.faces()) emit(face_vertices(mesh, f), 3, face_h[f.idx()], face_g[f.idx()]);
  // Springs: spring * |v_i - v_j|^2 on every edge.
  for (auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    const std::array<std::uint32_t, 3> vi{static_cast<std::uint32_t>(mesh.from_vertex_handle(h).idx()),
                                          static_cast<std::uint32_t>(mesh.to_vertex_handle(h).idx()), 0};
    Block H = Block::Zero();
    for (int d = 0; d < 3; ++d) H(d, d) = H(3 + d, 3 + d) = spring, H(d, 3 + d) = H(3 + d, d) = -spring;
    emit(vi, 2, H, Column::Zero());
  }
  // A vertex with no samples and no edges keeps its place.
  const double anchor = std::max(spring, 1e-300) * 1e-6;
  for (std::size_t i = 0; i < n; ++i)
    if (unknown[i] >= 0)
      for (int d = 0; d < 3; ++d) {
        triplets.emplace_back(3 * unknown[i] + d, 3 * unknown[i] + d, anchor);
        rhs(3 * unknown[i] + d) += anchor * x[i][d];
      }

  Eigen::SparseMatrix<double> a(3 * m, 3 * m);
  a.setFromTriplets(triplets.begin(), triplets.end());
  factorisation.factorise(a);
  const auto& ldlt = factorisation.ldlt;
  if (ldlt.info() != Eigen::Success) return result;
  const Eigen::VectorXd sol = ldlt.solve(rhs);
  if (ldlt.info() != Eigen::Success) return result;
  for (std::size_t i = 0; i < n; ++i)
    if (unknown[i] >= 0) {
      const Vec3 p(sol(3 * unknown[i]), sol(3 * unknown[i] + 1), sol(3 * unknown[i] + 2));
      if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) result[i] = p;
    }
  return result;
}

Vec3 normal_of(const std::array<Vec3, 3>& x) { return OpenMesh::cross(x[1] - x[0], x[2] - x[0]); }

// Moves to `target` every vertex it can without turning a face by more than
// the allowed angle against `reference` normals or degenerating it; a vertex
// of an invalid face goes back to `x`, until every face is valid.
// Returns how many vertices were held back. `min_area`: the absolute floor
// (degenerate_area_limit, what `meshsimp check` counts): the shape rule
// alone is scale-free, and a lone triangle whose corners are all free
// shrank to a point under it (dragon_vrip_res2 at 1%: 5 such faces).
// A face that did not oppose the original at the start (`opposed`:
// opposes_surface, what `meshsimp check --reference` counts as flipped) must
// not come to oppose it (dragon_vrip_res3 at 2%: 56 flipped faces, 5 without
// the fitting pass).
//
// `near` bounds each face's search: the original point of a forward sample
// (any refresh's: each is a point of the original) near the face's centroid.
std::size_t apply_valid(TriMesh& mesh, const std::vector<Vec3>& x, std::vector<Vec3>& target,
                        const std::vector<Vec3>& reference, double min_cos, double min_area,
                        const SurfaceIndex& original, const std::vector<char>& opposed, const std::vector<Vec3>& near) {
  std::vector<std::array<std::uint32_t, 3>> faces(mesh.n_faces());
  for (FH f : mesh.faces()) faces[f.idx()] = face_vertices(mesh, f);
  std::size_t held = 0;
  std::vector<char> bad(faces.size());
  // A face is checked again only when a corner was reverted in the last
  // round: the others' targets, hence their verdicts, did not change.
  std::vector<char> reverted(target.size(), 1);
  for (int round = 0; round < 64; ++round) {
    tbb::parallel_for(std::size_t(0), faces.size(), [&](std::size_t f) {
      const auto& v = faces[f];
      if (!reverted[v[0]] && !reverted[v[1]] && !reverted[v[2]]) return;
      const std::array<Vec3, 3> p{target[v[0]], target[v[1]], target[v[2]]};
      const Vec3 n = normal_of(p);
      const double len = n.norm(), ref = reference[f].norm();
      const double edges2 = (p[1] - p[0]).sqrnorm() + (p[2] - p[1]).sqrnorm() + (p[0] - p[2]).sqrnorm();
      // Same degeneracy rule as the collapse loop (post_kernel_refusal.cpp: kMinAreaToEdges2).
      bad[f] = !(len > 1e-6 * edges2) || !(0.5 * len > min_area) ||
               (ref > 0 && OpenMesh::dot(n, reference[f]) < min_cos * len * ref);
      const bool moved = target[v[0]] != x[v[0]] || target[v[1]] != x[v[1]] || target[v[2]] != x[v[2]];
      if (!bad[f] && moved && !opposed[f])
        bad[f] = opposes_surface(original, p[0], p[1], p[2], ((p[0] + p[1] + p[2]) / 3 - near[f]).norm());
    });
    std::vector<std::uint32_t> revert;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      if (!bad[f]) continue;
      for (std::uint32_t i : faces[f])
        if (target[i] != x[i]) revert.push_back(i);
    }
    if (revert.empty()) break;
    std::sort(revert.begin(), revert.end());
    revert.erase(std::unique(revert.begin(), revert.end()), revert.end());
    std::fill(reverted.begin(), reverted.end(), 0);
    for (std::uint32_t i : revert) target[i] = x[i], reverted[i] = 1;
    held += revert.size();
  }
  for (VH v : mesh.vertices()) mesh.set_point(v, target[v.idx()]);
  return held;
}

}  // namespace

FitResult fit_to_surface(TriMesh& mesh, const SurfaceIndex& original, const std::vector<Vec3>& reverse_points,
                         const std::vector<double>& reverse_weights, const FitOptions& options) {
  if (reverse_points.size() != reverse_weights.size())
    throw OptionError("fit_to_surface: " + std::to_string(reverse_points.size()) + " reverse points but " +
                      std::to_string(reverse_weights.size()) + " weights");
  if (!options.frozen.empty() && options.frozen.size() != mesh.n_vertices())
    throw OptionError("fit_to_surface: frozen mask size does not match the mesh");
  FitResult result;
  if (mesh.n_faces() == 0 || options.iterations <= 0) return result;
  const FaceLattice lattice = make_face_lattice(std::clamp(options.level, 0, 6));
  const double min_cos = std::cos(options.max_normal_angle_deg * M_PI / 180.0);

  std::vector<Vec3> reference(mesh.n_faces());
  for (FH f : mesh.faces()) {
    const auto v = face_vertices(mesh, f);
    reference[f.idx()] = normal_of({mesh.point(VH(v[0])), mesh.point(VH(v[1])), mesh.point(VH(v[2]))});
  }
  // The lattice point nearest the centroid, whose closest original point
  // bounds the searches of opposes_surface (see apply_valid).
  std::size_t central = 0;
  for (std::size_t i = 1; i < lattice.barycentric.size(); ++i) {
    auto off = [&](std::size_t j) {
      double sum = 0;
      for (double w : lattice.barycentric[j]) sum += (w - 1.0 / 3) * (w - 1.0 / 3);
      return sum;
    };
    if (off(i) < off(central)) central = i;
  }
  const std::size_t per_face = lattice.weight.size();
  std::vector<Vec3> near(mesh.n_faces());
  std::vector<char> opposed;  // at the start, set after the first refresh
  const std::vector<Vec3> start = positions(mesh);
  Vec3 lo(start[0]), hi(start[0]);
  for (const Vec3& p : start) lo.minimize(p), hi.maximize(p);
  const double tiny = 1e-9 * (hi - lo).norm();  // well above rounding, far below any distance we fit
  const double min_area = degenerate_area_limit((hi - lo).norm());

  // Each round measures the true energy (fresh closest points) of the
  // current positions. The solve's quadratic model holds only near the
  // closest points it was built from: a step that raised the true energy is
  // taken back and solved again with a stiffer tangential weight (x10, up to
  // point to point: on CAD's flat faces free sliding carries vertices over
  // creases, fandisk at 10% gained 22% at 1 and lost at 0.03), then at half
  // the length (backtracking), at most kHalvings times; then the pass ends.
  constexpr int kHalvings = 3;
  // Two sample sets in turn: each refresh fills the one the last solve did
  // not read, and the one it read bounds the refresh's searches.
  SampleSet sets[2];
  int fresh = 0;
  std::vector<SurfacePoint> at_edge;  // forward_samples' edge points, kept for its bounds
  Factorisation factorisation;
  std::vector<Vec3> from, solved;  // the step: from -> from + step * (solved - from)
  double from_energy = std::numeric_limits<double>::infinity(), step = 1;
  double tangential = std::clamp(options.tangential_weight, 0.0, 1.0);
  int solves = 0;
  double quartic = 0;  // fixed at the first refresh, so every round's energy is the same function
  bool quartic_set = false;
  while (true) {
    SampleSet& current = sets[fresh];
    const SampleSet& from_samples = sets[fresh ^ 1];
    // The last solve's samples bound the searches (none at the first refresh).
    forward_samples(mesh, original, lattice, tiny, from_samples.forward, current.forward, at_edge);
    reverse_samples(mesh, reverse_points, reverse_weights, tiny, from_samples.reverse, current.reverse);
    ++result.refreshes;
    const std::vector<Vec3> x = positions(mesh);
    for (std::size_t f = 0; f < near.size(); ++f) near[f] = current.forward[f * per_face + central].target;
    if (opposed.empty()) {
      opposed.resize(mesh.n_faces());
      tbb::parallel_for(std::size_t(0), opposed.size(), [&](std::size_t f) {
        const auto v = face_vertices(mesh, FH(static_cast<int>(f)));
        const Vec3 &a = x[v[0]], &b = x[v[1]], &c = x[v[2]];
        opposed[f] = opposes_surface(original, a, b, c, ((a + b + c) / 3 - near[f]).norm());
      });
    }
    if (solves == 0 && !quartic_set) quartic = quartic_coefficient(current, x, options.quartic_weight), quartic_set = true;
    const double e = energy(current, x, quartic);
    if (solves == 0) result.energy_before = e;
    if (!(e < from_energy)) {  // the last step went up: stiffer, shorter, or stop
      std::vector<Vec3> target(from.size());
      if (tangential < 1) {
        tangential = std::min(1.0, 10 * tangential);
        solved = solve(mesh, from_samples, from, options.frozen, options.relative_spring, tangential, factorisation);
        target = solved;
      } else if (step > std::ldexp(1.0, -kHalvings)) {
        step /= 2;
        for (std::size_t i = 0; i < from.size(); ++i) target[i] = from[i] + step * (solved[i] - from[i]);
      } else {
        for (VH v : mesh.vertices()) mesh.set_point(v, from[v.idx()]);
        break;
      }
      result.vertices_held += apply_valid(mesh, from, target, reference, min_cos, min_area, original, opposed, near);
      continue;
    }
    const bool converged = e > (1 - options.min_gain) * from_energy;
    from_energy = e;
    result.energy_after = e;
    result.iterations = solves;
    if (solves == options.iterations || converged) break;
    from = x;
    fresh ^= 1;  // `current` is the set the solves read now; the next refresh fills the other
    reweight(current, x, quartic);
    step = 1;
    solved = solve(mesh, current, x, options.frozen, options.relative_spring, tangential, factorisation);
    ++solves;
    std::vector<Vec3> target = solved;
    result.vertices_held += apply_valid(mesh, x, target, reference, min_cos, min_area, original, opposed, near);
  }
  for (VH v : mesh.vertices()) {
    if (mesh.point(v) != start[v.idx()]) ++result.vertices_moved;
  }
  return result;
}

}  // namespace meshsimp
