// SPDX-License-Identifier: Apache-2.0
// The attribute-aware cost (--attribute-weight; Garland-Heckbert 1998, Hoppe
// 1999): the collapse cost adds the weighed change of the attributes' quadric
// error to the geometric one, so collapses that smear colours, texture
// coordinates or normals come later.
//
// Each original face predicts every attribute channel linearly over its
// plane (Hoppe 1999: the gradient g and offset d with s = g.p + d at its
// three corners); a vertex's quadric sums its faces' area-weighed
// (s - g.p - d)^2, and the merged vertex's sums its ends'. At the new
// position p the best value s* is the area-weighed mean of the faces'
// predictions, and the quadric error is what is left: the spread of those
// predictions at p. The cost of a collapse adds weight x (that error at p
// less the ends' own errors at their positions), the same change-of-error
// form as the geometric costs. The placement stays the geometric one and the
// values are still fitted after the collapses (fit_attributes.h).
//
// Units: a weight W makes an attribute difference of 1 (colour channels in
// [0, 1], unit normals, texture coordinates) over an area cost as much as a
// distance of sqrt(W) bounding-box diagonals over the same area (the
// geometric costs integrate squared distances over area): the model scaled
// to a unit diagonal, as Garland and Heckbert scale it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "local_simplify/collapse_cost.h"
#include "mesh/attributes.h"

namespace meshsimp {

struct AttributeWeights {
  double color = 0, uv = 0, normal = 0;
  bool any() const { return color > 0 || uv > 0 || normal > 0; }
};

// "color=W,uv=W,normal=W" (any subset, any order; W finite and >= 0);
// throws OptionError naming what is wrong.
AttributeWeights parse_attribute_weights(const std::string& text);

// Sets options->attribute_values/attribute_weights from the mesh's
// attributes (one row per vertex of `attributes`): RGB in [0, 1], nx/ny/nz,
// texture u/v, each channel's weight W x diagonal^2 (the units above;
// `diagonal`: the whole input's, so regions of one job weigh alike).
// Throws OptionError when a weight > 0 names an attribute the mesh lacks.
void weigh_attributes(const MeshAttributes& attributes, const AttributeWeights& weights, double diagonal,
                      const std::string& source, SimplifyOptions* options);

// The per-vertex attribute quadrics of one run, merged as the engine
// collapses (kept by CostInputs across the schedule's switch of cost).
class AttributeQuadrics {
 public:
  AttributeQuadrics(const TriMesh& mesh, const SimplifyOptions& options);
  // The weighed quadric error of a's and b's summed quadric at p, less
  // their own errors where they are.
  double delta(TriMesh::VertexHandle a, TriMesh::VertexHandle b, const Vec3& p) const;
  void merge(TriMesh::VertexHandle removed, TriMesh::VertexHandle kept);
  void settle(TriMesh::VertexHandle v, const Vec3& p);  // v now stands at p

 private:
  // Per vertex: area, then per channel G(3) D GG(6: xx xy xz yy yz zz) GD(3) DD.
  static constexpr int kPerChannel = 14;
  double error(const double* q, const Vec3& p) const;
  const double* row(int v) const { return &data_[static_cast<std::size_t>(v) * stride_]; }
  std::vector<double> weights_;
  std::size_t stride_ = 0;
  Vec3 center_{0, 0, 0};
  double scale_ = 1;  // positions are (p - center) * scale inside, for the sums' precision
  std::vector<double> data_;
  std::vector<double> own_;  // each vertex's error at its position
};

// `geometric` with the attribute term added to every candidate's cost
// (Candidate::attribute_cost); the running RMS estimates stay geometric.
std::unique_ptr<CollapseCost> with_attribute_cost(std::unique_ptr<CollapseCost> geometric, const TriMesh& mesh,
                                                  AttributeQuadrics& quadrics);

}  // namespace meshsimp
