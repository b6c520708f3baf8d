// SPDX-License-Identifier: Apache-2.0
// qem (simplify.h): the Garland-Heckbert cost of a collapse, the summed
// quadric at the new position less the ends' own quadric errors. It samples
// nothing, so folds over the original are checked at the top of the queue
// (folds_original, original_orientation.h).
#pragma once

#include "local_simplify/collapse_cost.h"

namespace meshsimp {

class QemCost final : public CollapseCost {
 public:
  explicit QemCost(const CostInputs& in) : in_(in) {}

  void start(std::size_t, bool) override {}
  Refusal evaluate(TriMesh::VertexHandle a, TriMesh::VertexHandle b, const std::vector<PostFace>& post,
                   const std::vector<TriMesh::FaceHandle>& pre, bool movable, Vec3* p, Candidate* c) const override;
  bool folds(const std::vector<PostFace>& post, const Vec3& p) const override;
  void before_collapse(const Candidate& c, const std::vector<PostFace>&,
                       const std::vector<TriMesh::FaceHandle>&) override {
    total_ += c.cost;
  }
  void after_collapse(TriMesh::VertexHandle, const Candidate&, std::vector<TriMesh::FaceHandle>&) override {}
  void remove_face(TriMesh::FaceHandle, TriMesh::VertexHandle) override {}
  bool update_level(std::size_t) override { return false; }
  // sqrt(sum of committed costs / input area).
  double rms_after(const Candidate& c) const override {
    return rms_of(total_ + (c.delta_forward + c.cost), in_.original_area);
  }
  double rms() const override { return rms_of(total_ + 0, in_.original_area); }
  const std::vector<double>* vertex_distance2() const override { return nullptr; }

 private:
  const CostInputs& in_;
  double total_ = 0;
};

}  // namespace meshsimp
