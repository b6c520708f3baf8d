// SPDX-License-Identifier: Apache-2.0
// qem (simplify.h): the Garland-Heckbert cost of a collapse, the summed
// quadric at the new position less the ends' own quadric errors. It samples
// nothing, so folds over the original are checked at the top of the queue
// (folds_or_turns_against_original, original_orientation.h).
#pragma once

#include "local_simplify/collapse_cost.h"

namespace meshsimp {

class QemCost final : public CollapseCost {
 public:
  explicit QemCost(const CostInputs& in) : in_(in) {}

  void start(std::size_t, bool collapsed) override;
  Refusal evaluate(TriMesh::VertexHandle a, TriMesh::VertexHandle b, const std::vector<PostFace>& post,
                   const std::vector<TriMesh::FaceHandle>& pre, bool movable, Vec3* p, Candidate* c) const override;
  bool folds(const std::vector<PostFace>& post, const Vec3& p) const override;
  void before_collapse(const Candidate& c, const std::vector<PostFace>&,
                       const std::vector<TriMesh::FaceHandle>&) override;
  void after_collapse(TriMesh::VertexHandle kept, const Candidate&, std::vector<TriMesh::FaceHandle>&) override {
    vertex_d2_[kept.idx()] = kept_d2_;
  }
  void remove_face(TriMesh::FaceHandle, TriMesh::VertexHandle) override {}
  bool update_level(std::size_t) override { return false; }
  // sqrt(sum of committed costs / input area).
  double rms_after(const Candidate& c) const override {
    return rms_of(total_ + (c.delta_forward + c.cost), in_.original_area);
  }
  double rms() const override { return rms_of(total_ + 0, in_.original_area); }
  // Kept only to bound the searches of the checks at the top of the queue
  // (original_orientation.h): without them each was a search of the whole
  // original, a quarter of a qem run's time (bunny at 10%).
  const std::vector<double>* vertex_distance2() const override { return &vertex_d2_; }

 private:
  const CostInputs& in_;
  double total_ = 0;
  std::vector<double> vertex_d2_;
  double kept_d2_ = 0;  // the committed collapse's new vertex, from before_collapse to after_collapse
};

}  // namespace meshsimp
