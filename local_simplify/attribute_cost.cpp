// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/attribute_cost.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "mesh/bounding_box.h"
#include "mesh/errors.h"

namespace meshsimp {

AttributeWeights parse_attribute_weights(const std::string& text) {
  AttributeWeights w;
  std::stringstream items(text);
  std::string item;
  bool any_item = false;
  while (std::getline(items, item, ',')) {
    any_item = true;
    const std::size_t eq = item.find('=');
    const std::string name = item.substr(0, eq);
    double* target = name == "color" || name == "colour" ? &w.color
                     : name == "uv"                      ? &w.uv
                     : name == "normal"                  ? &w.normal
                                                         : nullptr;
    if (!target || eq == std::string::npos)
      throw OptionError("--attribute-weight: expected color=W, uv=W or normal=W, got '" + item + "'");
    const std::string number = item.substr(eq + 1);
    std::size_t used = 0;
    double value = -1;
    try {
      value = std::stod(number, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (number.empty() || used != number.size() || !(value >= 0) || !std::isfinite(value))
      throw OptionError("--attribute-weight: " + name + " needs a finite number >= 0, got '" + number + "'");
    *target = value;
  }
  if (!any_item) throw OptionError("--attribute-weight: expected color=W, uv=W or normal=W");
  return w;
}

void weigh_attributes(const MeshAttributes& attributes, const AttributeWeights& weights, double diagonal,
                      const std::string& source, SimplifyOptions* options) {
  options->attribute_values.clear();
  options->attribute_weights.clear();
  if (!weights.any()) return;
  struct Channel {
    int property;
    double weight;
    bool color;
  };
  std::vector<Channel> channels;
  auto add = [&](double weight, std::initializer_list<AttributeRole> roles, const char* what) {
    if (!(weight > 0)) return;
    for (const AttributeRole role : roles) {
      const int k = attributes.find(role);
      if (k < 0) throw OptionError("--attribute-weight: " + source + " has no " + what);
      channels.push_back({k, weight * diagonal * diagonal, std::string(role_kind(role)) == "colour"});
    }
  };
  add(weights.color, {AttributeRole::red, AttributeRole::green, AttributeRole::blue}, "colours");
  add(weights.uv, {AttributeRole::tex_u, AttributeRole::tex_v}, "texture coordinates");
  add(weights.normal, {AttributeRole::normal_x, AttributeRole::normal_y, AttributeRole::normal_z}, "normals");
  const std::size_t n = attributes.vertex[channels[0].property].values.size();
  options->attribute_values.resize(n * channels.size());
  for (std::size_t v = 0; v < n; ++v)
    for (std::size_t j = 0; j < channels.size(); ++j)
      options->attribute_values[v * channels.size() + j] =
          channels[j].color ? attributes.unit_color(channels[j].property, v)
                            : attributes.vertex[channels[j].property].values[v];
  for (const Channel& c : channels) options->attribute_weights.push_back(c.weight);
}

// A face thinner than this against its longest edge is left out: its
// gradient extrapolates its corners' differences without bound.
constexpr double kMinFaceAspect = 1e-3;

AttributeQuadrics::AttributeQuadrics(const TriMesh& mesh, const SimplifyOptions& options)
    : weights_(options.attribute_weights) {
  const std::size_t k = weights_.size(), n = mesh.n_vertices();
  if (options.attribute_values.size() != n * k)
    throw OptionError("attribute cost: " + std::to_string(options.attribute_values.size()) + " values for " +
                      std::to_string(n) + " vertices x " + std::to_string(k) + " channels");
  const BoundingBox box = bounding_box(mesh);
  center_ = (box.lo + box.hi) * 0.5;
  if (box.diagonal() > 0) scale_ = 1 / box.diagonal();
  stride_ = 1 + kPerChannel * k;
  data_.assign(n * stride_, 0.0);
  own_.assign(n, 0.0);
  for (const auto f : mesh.faces()) {
    int corner[3];
    Vec3 x[3];
    int i = 0;
    for (const auto v : mesh.fv_range(f)) {
      corner[i] = v.idx();
      x[i] = (mesh.point(v) - center_) * scale_;
      ++i;
    }
    const Vec3 normal = OpenMesh::cross(x[1] - x[0], x[2] - x[0]);  // 2 x area x unit normal
    const double n2 = normal.sqrnorm();
    const double longest = std::max({(x[1] - x[0]).sqrnorm(), (x[2] - x[1]).sqrnorm(), (x[0] - x[2]).sqrnorm()});
    if (!(n2 > 0) || std::sqrt(n2) < kMinFaceAspect * longest) continue;
    const double area = 0.5 * std::sqrt(n2);
    // The gradient of corner i's barycentric coordinate: normal x (its opposite edge) / |normal|^2.
    const Vec3 grad[3] = {OpenMesh::cross(normal, x[2] - x[1]) / n2, OpenMesh::cross(normal, x[0] - x[2]) / n2,
                          OpenMesh::cross(normal, x[1] - x[0]) / n2};
    const Vec3 sum_x = x[0] + x[1] + x[2];
    for (std::size_t j = 0; j < k; ++j) {
      double s[3];
      for (int c = 0; c < 3; ++c) s[c] = options.attribute_values[static_cast<std::size_t>(corner[c]) * k + j];
      const Vec3 g = grad[0] * s[0] + grad[1] * s[1] + grad[2] * s[2];
      const double d = (s[0] + s[1] + s[2] - OpenMesh::dot(g, sum_x)) / 3;
      const double term[kPerChannel] = {g[0],        g[1],        g[2],        d,           g[0] * g[0],
                                        g[0] * g[1], g[0] * g[2], g[1] * g[1], g[1] * g[2], g[2] * g[2],
                                        g[0] * d,    g[1] * d,    g[2] * d,    d * d};
      for (int c = 0; c < 3; ++c) {
        double* q = &data_[static_cast<std::size_t>(corner[c]) * stride_ + 1 + kPerChannel * j];
        for (int t = 0; t < kPerChannel; ++t) q[t] += area * term[t];
      }
    }
    for (int c = 0; c < 3; ++c) data_[static_cast<std::size_t>(corner[c]) * stride_] += area;
  }
  for (const auto v : mesh.vertices()) own_[v.idx()] = error(row(v.idx()), mesh.point(v));
}

double AttributeQuadrics::error(const double* q, const Vec3& p) const {
  const double area = q[0];
  if (!(area > 0)) return 0;
  const Vec3 x = (p - center_) * scale_;
  double sum = 0;
  for (std::size_t j = 0; j < weights_.size(); ++j) {
    const double* c = q + 1 + kPerChannel * j;
    const double mean = c[0] * x[0] + c[1] * x[1] + c[2] * x[2] + c[3];  // area x the mean prediction
    const double square = c[4] * x[0] * x[0] + 2 * c[5] * x[0] * x[1] + 2 * c[6] * x[0] * x[2] +
                          c[7] * x[1] * x[1] + 2 * c[8] * x[1] * x[2] + c[9] * x[2] * x[2] +
                          2 * (c[10] * x[0] + c[11] * x[1] + c[12] * x[2]) + c[13];
    sum += weights_[j] * std::max(0.0, square - mean * mean / area);
  }
  return sum / (scale_ * scale_);  // areas back in model units
}

double AttributeQuadrics::delta(TriMesh::VertexHandle a, TriMesh::VertexHandle b, const Vec3& p) const {
  thread_local std::vector<double> sum;
  sum.resize(stride_);
  const double *qa = row(a.idx()), *qb = row(b.idx());
  for (std::size_t t = 0; t < stride_; ++t) sum[t] = qa[t] + qb[t];
  return error(sum.data(), p) - own_[a.idx()] - own_[b.idx()];
}

void AttributeQuadrics::merge(TriMesh::VertexHandle removed, TriMesh::VertexHandle kept) {
  double* qk = &data_[static_cast<std::size_t>(kept.idx()) * stride_];
  const double* qr = row(removed.idx());
  for (std::size_t t = 0; t < stride_; ++t) qk[t] += qr[t];
}

void AttributeQuadrics::settle(TriMesh::VertexHandle v, const Vec3& p) { own_[v.idx()] = error(row(v.idx()), p); }

namespace {

class AttributeAwareCost final : public CollapseCost {
 public:
  AttributeAwareCost(std::unique_ptr<CollapseCost> geometric, const TriMesh& mesh, AttributeQuadrics& quadrics)
      : geometric_(std::move(geometric)), mesh_(mesh), quadrics_(quadrics) {}

  void start(std::size_t faces, bool collapsed) override { geometric_->start(faces, collapsed); }
  Refusal evaluate(TriMesh::VertexHandle a, TriMesh::VertexHandle b, const std::vector<PostFace>& post,
                   const std::vector<TriMesh::FaceHandle>& pre, bool movable, Vec3* p, Candidate* c) const override {
    const Refusal why = geometric_->evaluate(a, b, post, pre, movable, p, c);
    if (why != Refusal::none) return why;
    c->attribute_cost = quadrics_.delta(a, b, *p);
    c->cost += c->attribute_cost;
    return why;
  }
  bool folds(const std::vector<PostFace>& post, const Vec3& p) const override { return geometric_->folds(post, p); }
  void before_collapse(const Candidate& c, const std::vector<PostFace>& post,
                       const std::vector<TriMesh::FaceHandle>& pre) override {
    geometric_->before_collapse(geometric(c), post, pre);
    quadrics_.merge(mesh_.from_vertex_handle(c.halfedge), mesh_.to_vertex_handle(c.halfedge));
  }
  void after_collapse(TriMesh::VertexHandle kept, const Candidate& c,
                      std::vector<TriMesh::FaceHandle>& touched) override {
    geometric_->after_collapse(kept, geometric(c), touched);
    quadrics_.settle(kept, c.position);
  }
  void remove_face(TriMesh::FaceHandle f, TriMesh::VertexHandle anchor) override {
    geometric_->remove_face(f, anchor);
  }
  bool update_level(std::size_t faces) override { return geometric_->update_level(faces); }
  double rms_after(const Candidate& c) const override { return geometric_->rms_after(geometric(c)); }
  double rms() const override { return geometric_->rms(); }
  const std::vector<double>* vertex_distance2() const override { return geometric_->vertex_distance2(); }

 private:
  // c as the geometric cost made it: the running estimates are of geometry.
  static Candidate geometric(const Candidate& c) {
    Candidate g = c;
    g.cost -= c.attribute_cost;
    g.attribute_cost = 0;
    return g;
  }
  std::unique_ptr<CollapseCost> geometric_;
  const TriMesh& mesh_;
  AttributeQuadrics& quadrics_;
};

}  // namespace

std::unique_ptr<CollapseCost> with_attribute_cost(std::unique_ptr<CollapseCost> geometric, const TriMesh& mesh,
                                                  AttributeQuadrics& quadrics) {
  return std::make_unique<AttributeAwareCost>(std::move(geometric), mesh, quadrics);
}

}  // namespace meshsimp
