// SPDX-License-Identifier: Apache-2.0
// amqe and smqe (simplify.h, thesis 4.3-4.4): the change of the squared
// distance between the simplified and the original surface that a collapse
// causes, measured on lattice samples of the faces it changes (AmqeCost);
// SmqeCost adds the reverse term, the original's vertices as samples, each
// attributed to its nearest current face.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "local_simplify/collapse_cost.h"
#include "local_simplify/face_lattice.h"

namespace meshsimp {

class AmqeCost : public CollapseCost {
 public:
  // min_level: the lowest sampling level this cost uses (surface_cost.cpp).
  AmqeCost(const CostInputs& in, int min_level) : in_(in), min_level_(min_level) {}

  void start(std::size_t faces, bool collapsed) override;
  Refusal evaluate(TriMesh::VertexHandle a, TriMesh::VertexHandle b, const std::vector<PostFace>& post,
                   const std::vector<TriMesh::FaceHandle>& pre, bool movable, Vec3* p, Candidate* c) const override;
  bool folds(const std::vector<PostFace>& post, const Vec3& p) const override;
  void before_collapse(const Candidate& c, const std::vector<PostFace>& post,
                       const std::vector<TriMesh::FaceHandle>& pre) override;
  void after_collapse(TriMesh::VertexHandle kept, const Candidate& c,
                      std::vector<TriMesh::FaceHandle>& touched) override;
  void remove_face(TriMesh::FaceHandle f, TriMesh::VertexHandle anchor) override;
  bool update_level(std::size_t faces) override;
  double rms_after(const Candidate& c) const override {
    return estimate(c.delta_forward, c.delta_reverse, c.delta_area);
  }
  double rms() const override { return estimate(0, 0, 0); }
  const std::vector<double>* vertex_distance2() const override { return &vertex_d2_; }

 protected:
  // sqrt(D/A), D and A the sums of face terms and areas, changed by the deltas.
  virtual double estimate(double d_forward, double d_reverse, double d_area) const;

  const CostInputs& in_;
  double total_forward_ = 0, total_area_ = 0;

 private:
  int level_for(std::size_t faces) const;
  void recompute_face_terms();
  // The face term of a current face, its side samples from edge_samples_.
  double face_term(TriMesh::FaceHandle f) const;
  // The n - 1 lattice samples inside segment a -> b (n = 2^level), from a.
  void sample_segment(const Vec3& a, double a_d2, const Vec3& b, double b_d2, EdgeSample* out) const;
  void sample_edge(TriMesh::EdgeHandle e);
  SideSamples edge_side(TriMesh::HalfedgeHandle h) const;
  // Sum of the post-kernel's face terms; NaN when a face would be folded
  // over (most of its samples' closest original triangles face the other way).
  double post_forward(const std::vector<PostFace>& post, const Vec3& p, double p_d2, double* area) const;

  const int min_level_;
  int level_ = 0;
  std::vector<FaceLattice> lattices_;
  std::vector<double> vertex_d2_, face_error_, face_area_;
  // Each live edge's 2^level - 1 inner lattice samples, from the from-vertex of
  // its halfedge 0. A post-kernel face's outer side (between its two unmoved
  // corners) is such an edge: every candidate reads them instead of querying.
  // Stored by slot (edge_slot_): only the edges live when the level was set
  // get one (collapses only remove edges), not every edge of the input.
  std::vector<EdgeSample> edge_samples_;
  std::vector<std::uint32_t> edge_slot_;
};

class SmqeCost final : public AmqeCost {
 public:
  SmqeCost(const CostInputs& in, int min_level) : AmqeCost(in, min_level) {}

  void start(std::size_t faces, bool collapsed) override;
  Refusal evaluate(TriMesh::VertexHandle a, TriMesh::VertexHandle b, const std::vector<PostFace>& post,
                   const std::vector<TriMesh::FaceHandle>& pre, bool movable, Vec3* p, Candidate* c) const override;
  void before_collapse(const Candidate& c, const std::vector<PostFace>& post,
                       const std::vector<TriMesh::FaceHandle>& pre) override;
  void after_collapse(TriMesh::VertexHandle kept, const Candidate& c,
                      std::vector<TriMesh::FaceHandle>& touched) override;
  void remove_face(TriMesh::FaceHandle f, TriMesh::VertexHandle anchor) override;

 protected:
  // sqrt((D + R) / (A + A_orig)), R the reverse samples' weighted sum.
  double estimate(double d_forward, double d_reverse, double d_area) const override;

 private:
  // Every input vertex to its nearest current face (the schedule's switch).
  void attribute_to_current_faces();
  // Faces sharing a vertex with the post-kernel, outside the pre-kernel: the
  // ring the reverse samples may move to.
  void ring_faces(const std::vector<PostFace>& post, const std::vector<TriMesh::FaceHandle>& pre,
                  std::vector<TriMesh::FaceHandle>& ring) const;
  // Nearest face among post (moved) + ring for each reverse sample of `pre`;
  // calls visit(sample, face, d2).
  template <class Visit>
  void attribute_samples(const std::vector<PostFace>& post, const std::vector<TriMesh::FaceHandle>& pre,
                         const std::vector<TriMesh::FaceHandle>& ring, const Vec3& p, Visit visit) const;

  std::vector<Vec3> sample_point_;
  std::vector<double> sample_weight_, sample_d2_;
  std::vector<std::vector<std::uint32_t>> face_samples_;
  double total_reverse_ = 0;
  // A commit's re-attributed samples, decided before the collapse, filed after it.
  std::vector<std::pair<std::uint32_t, TriMesh::FaceHandle>> moved_samples_;
};

}  // namespace meshsimp
