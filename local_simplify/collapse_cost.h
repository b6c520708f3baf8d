// SPDX-License-Identifier: Apache-2.0
// The cost that orders the collapses (simplify.h: qem, amqe, smqe), behind one
// interface, as CGAL's Get_cost and OpenMesh's decimater modules: the engine
// asks it for a candidate's cost and tells it every change of the mesh; the
// terms it keeps (quadric totals, face terms, reverse samples) are its own.
// The schedule's switch from qem to the accurate metric is a new cost object.
//
// The calls, in the engine's order: start() once the mesh is as the cost
// should see it; evaluate() from many threads (reads only); for each commit
// before_collapse(), the engine's mesh.collapse(), after_collapse(); for a
// twin group's lone triangle remove_face() before it is deleted;
// update_level() after each commit.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "local_simplify/collapse_kernel.h"
#include "local_simplify/quadric.h"
#include "local_simplify/simplify.h"

namespace meshsimp {

class SurfaceIndex;
class AttributeQuadrics;

// What a cost reads from the engine; all of it outlives the cost.
struct CostInputs {
  const TriMesh& mesh;
  const SimplifyOptions& options;
  const SurfaceIndex& original;           // the surface distances are measured against
  const std::vector<Quadric>& quadrics;   // per vertex, kept by the engine (placement needs them too)
  std::size_t original_faces = 0;         // the input's face count (the sampling level)
  double original_area = 0;               // the input's area
  const std::vector<Vec3>& input_points;  // SMQE's reverse samples (empty otherwise)
  const std::vector<double>& input_weights;
  WorkCounters& work;
  // With SimplifyOptions::attribute_weights: the attribute quadrics, made by
  // the first make_collapse_cost and kept for the costs after it (the
  // schedule's switch), since commits merge them.
  mutable std::shared_ptr<AttributeQuadrics> attribute_quadrics;
};

class CollapseCost {
 public:
  virtual ~CollapseCost() = default;

  // Sets the terms up from the mesh as it is now, with `faces` live faces;
  // `collapsed`: some collapses happened already (the schedule's switch), so
  // vertices may lie off the original.
  virtual void start(std::size_t faces, bool collapsed) = 0;

  // The cost of collapsing h (an edge a-b, a = from of its halfedge 0) with
  // its kernel, the new vertex at *p (the placement's point; a cost may move
  // it when `movable`, thesis 4.6). Fills c's cost, position_d2 and deltas;
  // returns why not when the collapse is refused (Refusal::none otherwise).
  virtual Refusal evaluate(TriMesh::VertexHandle a, TriMesh::VertexHandle b, const std::vector<PostFace>& post,
                           const std::vector<TriMesh::FaceHandle>& pre, bool movable, Vec3* p, Candidate* c) const = 0;

  // Whether the collapse folds a face over the original or turns one against
  // it (original_orientation.h) as far as the checks at the top of the queue
  // see them: a cost that samples faces refuses folds while evaluating and
  // checks the turn only; qem checks both, sharing their searches. The turn
  // in core only: a caller's reference (a region and its halo, the seams'
  // faces) does not cover every face, and a far closest triangle says nothing.
  virtual bool folds(const std::vector<PostFace>& post, const Vec3& p) const = 0;

  // Commit c: before the mesh changes (the kernel is c's), then after it
  // (kept has moved to c.position). `touched` receives the faces whose terms
  // changed beyond the new vertex's one-ring (SMQE: re-attributed samples).
  virtual void before_collapse(const Candidate& c, const std::vector<PostFace>& post,
                               const std::vector<TriMesh::FaceHandle>& pre) = 0;
  virtual void after_collapse(TriMesh::VertexHandle kept, const Candidate& c,
                              std::vector<TriMesh::FaceHandle>& touched) = 0;
  // A lone triangle about to be deleted (a twin group's step); its samples
  // go to the nearest face around anchor.
  virtual void remove_face(TriMesh::FaceHandle f, TriMesh::VertexHandle anchor) = 0;
  // The face count is now `faces`: true when the terms changed (a new
  // sampling level), so every candidate must be evaluated again.
  virtual bool update_level(std::size_t faces) = 0;

  // The running RMS estimate (SimplifyOptions::max_error): after c, and now.
  virtual double rms_after(const Candidate& c) const = 0;
  virtual double rms() const = 0;

  // Each vertex's squared distance to the original, when the cost keeps
  // them (search bounds for other rules); nullptr otherwise.
  virtual const std::vector<double>* vertex_distance2() const = 0;
};

// The cost of `metric` (qem: qem_cost.h; amqe, smqe: surface_cost.h).
std::unique_ptr<CollapseCost> make_collapse_cost(Metric metric, const CostInputs& inputs);

// sqrt(sum / area), the running estimates' common form; 0 when an
// all-degenerate mesh has no area and nothing moved off it.
double rms_of(double sum, double area);

}  // namespace meshsimp
