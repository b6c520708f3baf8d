// SPDX-License-Identifier: Apache-2.0
// The collapse engine: iterative edge collapse on an OpenMesh triangle mesh,
// ordered by one of three costs, with QEM placement.
//
// The parts, each its own unit as in CGAL's and OpenMesh's decimaters (cost,
// placement, validity rules, stop conditions), driven by simplify.cpp:
//   cost        collapse_cost.h, one interface: qem_cost.h, surface_cost.h (amqe, smqe)
//   placement   placement.h
//   validity    link_condition.h, post_kernel_refusal.h, original_orientation.h,
//               kind_rules.h, face_grid.h, deviation_bound.h
//   stop        stop_condition.h
//
//   qem   Garland-Heckbert quadric error (area-weighted face planes plus
//         boundary constraint planes). Our baseline on identical machinery.
//   amqe  Accurate Measure of Quadratic Error (thesis 4.3): every face of the
//         simplified mesh is sampled on its 1:4-subdivision lattice of level
//         noSub = floor(log4(F_original / F_current)) (clamped to
//         [min_subdivision, max_subdivision], and at least 2: with no
//         reverse term, only interior samples see a face bridging a gap
//         between points of the surface); each sample's exact squared
//         distance to the ORIGINAL surface comes from a static Embree BVH.
//         A face's term is its area times the lattice quadrature of d^2; a
//         candidate collapse costs (sum over its post-kernel) - (sum over its
//         pre-kernel), i.e. the change of D in eq. 4.2.
//   smqe  AMQE plus the reverse term (thesis 4.4): every original vertex is a
//         sample with weight area/3 of its original faces, attributed to its
//         nearest current face. A candidate recomputes only the samples
//         attributed to its pre-kernel, against the post-kernel and one ring of
//         faces around it; a committed collapse re-attributes them the same way.
//
// Placement (placement.h): the QEM optimum of the edge's summed quadric,
// Lindstrom's SVD fallback (eq. 4.28) when the quadric is rank-deficient,
// optionally refined by the thesis's volume-based iterations (eq. 4.33-4.34).
//
// Schedule (qem_until): the thesis simplified Horse with AMQE to 2000
// vertices before SMQE; here collapses are ordered by qem until the vertex
// count reaches qem_until x the target, then by the chosen metric, whose
// terms are set up from the mesh as it is then (every vertex's distance to
// the original, every input vertex attributed to its nearest current face):
// the engine replaces its cost object.
// The accurate metric decides the collapses that matter most, the last ones,
// at a fraction of its cost from the start.
//
// Fitting (fit_iterations): after the last collapse the vertices move to
// minimise the two-sided squared distance to the original
// (local_simplify/fit_to_surface.h, Hoppe et al. 1993), in flip_rounds
// rounds, each first flipping the edges whose flip lowers that distance
// (local_simplify/flip_to_surface.h, Hoppe's swaps), then fitting. The
// original side of that distance is sampled at the input's vertices and face
// centroids (weights A/6 and A/2 per face).
//
// Re-evaluation: a collapse changes the faces around the new vertex v, so the
// cost of every edge with an endpoint in the closed one-ring of v changes (its
// pre- and post-kernels touch those faces); for smqe also every edge touching
// a face that received re-attributed samples. Exactly those edges are marked
// dirty. Lazily: a dirty edge keeps its queue entry and is re-evaluated (in
// parallel batches) when that entry reaches the top, then re-queued with its
// new cost; an edge is collapsed only when it is clean at the top. Collapses
// nearby mostly raise a cost, so the old key is mostly a lower bound and the
// order stays the eager one; it saves ~4x of the evaluations. SMQE's reverse
// attributions outside that region are left as they are (the thesis's
// locality approximation).
//
// Validity: a collapse is refused when OpenMesh's link condition
// (is_collapse_ok) fails, when a face of the post-kernel would flip (its normal
// turns by more than max_normal_angle), become degenerate or fold over the
// original (most of its samples' closest original triangles face the other
// way; for qem, its centroid's, checked when the candidate reaches the top of
// the queue), when both
// endpoints are frozen, or when it would remove the last 3 faces of an island.
// A frozen vertex never moves and is never removed: an edge with one frozen
// endpoint can only collapse into it.
//
// Vertex kinds (local_simplify/vertex_kind.h): when the mesh has twins (the
// reader's copies of a non-manifold vertex) or the caller marks seams, the
// kind table decides which endpoint may be removed. A twin collapses onto
// another twin only with its whole group (onto a plain neighbour its copy
// leaves the group alone, vertex_kind.h): the edge that reached the top of the queue carries
// the cost, and every other copy collapses onto a copy of the kept vertex it
// shares an edge with (a copy whose face is a lone triangle, e.g. a fin on a
// non-manifold edge, loses that face: it became degenerate). Vertex counts
// and targets count each group once, as the written file does.
//
// Determinism: costs are computed in parallel but each in a fixed order, the
// queue breaks ties by edge index, and the collapse loop is sequential, so the
// result does not depend on the thread count.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "local_simplify/topological_floor.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

enum class Metric { qem, amqe, smqe };

Metric parse_metric(const std::string& name);  // throws OptionError
const char* metric_name(Metric metric);

// One committed collapse, for audit traces: `removed` merged into `kept`,
// which moved to `position`. Vertex indices are those of the input mesh.
struct CollapseRecord {
  std::uint32_t removed;
  std::uint32_t kept;
  Vec3 position;
  double cost;
};

struct SimplifyOptions {
  Metric metric = Metric::smqe;

  // Stop conditions; the first one reached stops the run. 0 means unset. At
  // least one of the targets or max_error must be set.
  std::size_t target_vertices = 0;
  std::size_t target_faces = 0;
  double target_ratio = 0;  // of the input vertex count, in (0, 1]
  // Stop before a collapse would raise the metric's running RMS estimate above
  // this (model units): sqrt(D/A) for amqe, sqrt((D+R)/(A+A_orig)) for smqe,
  // sqrt(sum of quadric costs / A) for qem.
  double max_error = std::numeric_limits<double>::infinity();

  int optimize_placement = 0;        // volume-based refinement iterations (eq. 4.34)
  int min_subdivision = 1;           // lower clamp of noSub (0 = corners only; amqe uses at least 2)
  int max_subdivision = 4;           // upper clamp of noSub (thesis: no gain above 4)
  double max_normal_angle_deg = 90;  // refuse collapses turning a face more than this
  double boundary_weight = 1.0;      // weight of QEM boundary constraint planes
  // Final fitting pass (local_simplify/fit_to_surface.h): this many
  // closest-point refreshes and least-squares solves moving the remaining
  // vertices toward the original surface, both directions; 0 = off.
  int fit_iterations = 0;
  // Rounds of edge flips + fitting in that pass (0 = fit once, no flips).
  // Measured (default options, 6 meshes x 10/2/1%): two-sided RMS -0.5 to
  // -3% in 17 of 18 cells at 3 rounds; Hausdorff mixed (-18% to +31%).
  int flip_rounds = 3;
  // The fit's quartic term (FitOptions::quartic_weight): the squared
  // distance plus fit_quartic * d^4 / (mean d^2), so the fit also pulls in the
  // largest deviations. Measured on 19 cells (11 meshes at 10/2/1%, vs CGAL and meshoptimizer):
  // Hausdorff / best peer median 0.73 -> 0.60, worst 1.14 -> 0.87; two-sided
  // RMS median +1%; 0 = plain least squares.
  double fit_quartic = 2;
  // Refuse every collapse after which a moved face would cross another
  // current face (distance/triangle_intersect.h, the test `meshsimp check`
  // counts), against a grid of the current faces. The fitting pass and its
  // flips do not run then (they move vertices without this test).
  bool no_self_intersections = false;
  // A guaranteed two-sided bound, in model units (infinity = off): every
  // collapse is refused that could put any point of either surface farther
  // than this from the other (local_simplify/deviation_bound.h: certificates
  // from corner distances, convexity and the Lipschitz bound, conservative).
  // When no collapse is left under it the run stops (StopReason::
  // max_deviation). The fitting pass and its flips do not run then (they move
  // vertices without the proof). Needs reference == nullptr (the input itself).
  // Measured against the input as the engine holds it, in double precision:
  // coordinates rounded on writing (e.g. PLY float) are the caller's margin.
  double max_deviation = std::numeric_limits<double>::infinity();
  // The thesis's schedule (it took Horse to 2000 vertices with a cheap metric
  // before the accurate one): collapses are ordered by qem until the vertex
  // count falls to this multiple of the target (a face target counts as half
  // as many vertices), then by `metric`. 0 = `metric` from the start. Only
  // with a vertex or face target and no max_error (the running estimates of
  // the two metrics are not comparable).
  double qem_until = 0;

  // Vertices that must not move or disappear, by input vertex index; empty or
  // of size n_vertices().
  std::vector<std::uint8_t> frozen;
  // Per input vertex, a VertexKind the caller knows and the mesh does not
  // (local_simplify/vertex_kind.h): `seam` (e.g. set by an attribute pass for
  // a UV or normal seam) and `locked` (as frozen) are read, any other value
  // means "from the mesh". Empty or of size n_vertices(). Border vertices come
  // from the mesh, twins from the reader's twin property (mesh/twin_vertices.h).
  std::vector<std::uint8_t> vertex_kind;
  // The twins are a cut mesh's seam sides (local_simplify/simplify_attributes.h),
  // so the written mesh, twins merged, is two-manifold there: every collapse
  // also keeps that mesh's link condition (no hole a seam reaches closes, no
  // two borders pinch together). Off: twins are non-manifold fans.
  bool twins_join_manifold = false;

  // Attribute-aware cost (local_simplify/attribute_cost.h; Garland-Heckbert
  // 1998, Hoppe 1999): per input vertex attribute_weights.size() values,
  // row-major; the collapse cost adds each channel's weighed change of its
  // quadric error. Empty = geometry only (weigh_attributes fills them).
  std::vector<double> attribute_values;
  std::vector<double> attribute_weights;

  // The surface distances are measured against (AMQE/SMQE costs, the fold
  // check); nullptr = the input mesh itself. The partitioned pipeline passes
  // an index over a region plus its halo, so errors near a region border are
  // measured against the true neighbouring surface. Not owned. SMQE's reverse
  // samples stay the input mesh's vertices.
  const class SurfaceIndex* reference = nullptr;

  // Called from the collapse loop (one thread) with the fraction done.
  std::function<void(double)> progress;
  // Called for every committed collapse, in order.
  std::function<void(const CollapseRecord&)> audit;
};

// The validity rules, each a reason to refuse a collapse (see "Validity" above).
enum class Refusal {
  none,
  frozen,          // both endpoints frozen
  link_condition,  // the link condition or a degeneracy it misses (too low valence, last faces of an island)
  frozen_border,   // would join two frozen vertices by a new edge
  degenerate,      // a face of the post-kernel would have (almost) no area
  flip,            // a face would turn by more than max_normal_angle_deg
  folds_original,  // a face would lie folded over the original surface
  not_finite,      // the cost is not a finite number
  vertex_kind,     // the kind table forbids it (local_simplify/vertex_kind.h), or a twin lacks a partner
  hole_of_three,   // a boundary edge of a 3-edge hole: the hole would close (a holed mesh's floor)
  last_shared_edge,  // a non-manifold edge whose pages share no other edge: they would touch at a point only
  self_intersection,  // a moved face would cross another face (no_self_intersections)
  deviation,          // the deviation bound could not be proved after it (max_deviation)
};
constexpr std::size_t kRefusalKinds = 13;
const char* refusal_name(Refusal refusal);  // "link condition", ...

// Why the collapse loop ended: a stop condition of SimplifyOptions was
// reached, or no edge was left that the validity rules allow to collapse.
// max_deviation: the queue ran empty with at least one collapse refused by the
// deviation bound (no collapse left under it).
enum class StopReason { not_run, target_vertices, target_faces, max_error, no_valid_collapse, max_deviation };
const char* stop_reason_name(StopReason reason);  // "target vertices", ...
// Whether `reason` is one of the targets the caller asked for.
inline bool target_reached(StopReason reason) {
  return reason == StopReason::target_vertices || reason == StopReason::target_faces || reason == StopReason::max_error ||
         reason == StopReason::max_deviation;
}

struct SimplifyResult {
  std::size_t input_vertices = 0, input_faces = 0;
  std::size_t vertices = 0, faces = 0;
  std::size_t collapses = 0;
  std::size_t rejected_candidates = 0;  // popped but invalid (flip, link condition, ...)
  double estimated_rms = 0;             // the metric's running estimate at the end
  StopReason stop = StopReason::not_run;
  // At the end, the live edges that could not collapse, by the rule that
  // refused them (index: Refusal). When the run stopped with no valid
  // collapse left, these say which rules kept it above its target.
  std::array<std::size_t, kRefusalKinds> refused{};
  // When no target was reached: the fewest vertices the output's topology
  // allows under collapses that keep it (topological_floor.h), counted as
  // written; how much of the gap to the target the topology explains.
  bool floor_computed = false;
  TopologicalFloor floor;
  std::size_t target_vertices = 0;  // the vertex target as written (the larger of count and ratio); 0 = none
  double seconds = 0;
  double fit_seconds = 0;  // part of `seconds` spent in the fitting pass
  std::size_t flips = 0;   // edges flipped by the fitting pass
  // max_deviation: twin-group steps skipped after their group was checked
  // (their copy's link changed meanwhile); the bound is not proved near them.
  std::size_t unproved_steps = 0;
  // Work done, counted (not timed) for tests that pin how it grows with the
  // input: candidate evaluations, and those that got past the topological
  // checks to a kernel and a cost; the faces of those kernels (the pre- and
  // post-collapse faces plus, for smqe, the ring the reverse samples may move
  // to); and the (reverse sample, kernel face) pairs examined to attribute
  // the samples, in evaluations and commits.
  struct Work {
    std::uint64_t evaluations = 0, kernels = 0, kernel_faces = 0, reverse_pairs = 0;
  } work;
};

// Simplifies `mesh` in place and garbage-collects it. OpenMesh vertex
// properties the caller attached survive (they are permuted with the vertices).
// Throws OptionError for impossible options.
SimplifyResult simplify(TriMesh& mesh, const SimplifyOptions& options);

}  // namespace meshsimp
