// SPDX-License-Identifier: Apache-2.0
#include "distance/surface_index.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "distance/point_triangle.h"
#include "mesh/errors.h"

namespace meshsimp {

namespace {
// Per triangle, two cheap lower bounds of the distance checked before the
// exact test: its supporting plane and its bounding sphere. The callback
// sees every triangle whose leaf box meets the search sphere, most of them
// far from the answer, and these reject them without the full test.
struct TriangleBounds {
  Vec3 normal;  // unit, or zero for a degenerate triangle
  double offset;
  Vec3 center;
  double radius;
};
}  // namespace

struct SurfaceIndex::Impl {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // Absolute slack added to every search radius: Embree works on float copies
  // of the points and boxes, off by up to ~1e-7 of the coordinates' magnitude.
  double pad = 0;
  std::vector<TriangleBounds> bounds;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

// Embree reports errors through a callback; we turn the first one into an
// exception at the call that caused it.
void throw_on_error(RTCDevice device, const char* what) {
  const RTCError code = rtcGetDeviceError(device);
  if (code != RTC_ERROR_NONE)
    throw std::runtime_error(std::string("Embree error ") + std::to_string(static_cast<int>(code)) + " in " + what);
}

struct QueryState {
  const std::vector<Vec3>* vertices;
  const std::vector<std::array<std::uint32_t, 3>>* triangles;
  const std::vector<TriangleBounds>* bounds;
  Vec3 p;
  double pad;
  double slack;    // absolute rounding allowance of the lower bounds
  double reject2;  // squared distance beyond which a triangle cannot be the answer
  SurfacePoint best;
};

bool query_triangle(RTCPointQueryFunctionArguments* args) {
  auto* state = static_cast<QueryState*>(args->userPtr);
  const std::uint32_t id = args->primID;
  const auto& t = (*state->triangles)[id];
  const auto& v = *state->vertices;
  const TriangleBounds& bound = (*state->bounds)[id];
  const double best = std::min(state->best.distance2, state->reject2);
  // Both bounds are lowered by `slack` so rounding cannot lift them above
  // the exact distance of a triangle that is the answer (or ties with it).
  const double plane = std::abs(OpenMesh::dot(bound.normal, state->p) + bound.offset) - state->slack;
  if (plane > 0 && plane * plane > best) return false;
  const double sphere = (state->p - bound.center).norm() - bound.radius - state->slack;
  if (sphere > 0 && sphere * sphere > best) return false;
  const TrianglePoint hit = closest_point_on_triangle(state->p, v[t[0]], v[t[1]], v[t[2]]);
  if (hit.distance2 > state->reject2) return false;
  if (hit.distance2 < state->best.distance2 || (hit.distance2 == state->best.distance2 && id < state->best.triangle)) {
    state->best = SurfacePoint{hit.distance2, hit.point, id};
    // Shrink the search sphere, padded so a float box touching the true
    // closest point is not culled.
    const float radius = static_cast<float>(std::sqrt(hit.distance2) + state->pad);
    if (radius < args->query->radius) {
      args->query->radius = radius;
      return true;
    }
  }
  return false;
}

}  // namespace

namespace {
// One Embree device for the process: creating one starts its build threads,
// and the fitting pass and the flips build an index of the current mesh at
// every closest-point refresh. Embree devices are thread-safe; each index
// retains it.
RTCDevice shared_device() {
  static const RTCDevice device = rtcNewDevice("threads=0");  // Embree's own threads only for the build
  return device;
}

std::vector<Vec3> mesh_vertices(const TriMesh& mesh) {
  std::vector<Vec3> vertices(mesh.n_vertices());
  for (auto v : mesh.all_vertices()) vertices[v.idx()] = mesh.point(v);
  return vertices;
}
std::vector<std::array<std::uint32_t, 3>> mesh_triangles(const TriMesh& mesh) {
  std::vector<std::array<std::uint32_t, 3>> triangles;
  triangles.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {  // skips deleted faces
    auto h = f.halfedge();
    triangles.push_back({static_cast<std::uint32_t>(h.to().idx()), static_cast<std::uint32_t>(h.next().to().idx()),
                         static_cast<std::uint32_t>(h.from().idx())});
  }
  return triangles;
}
}  // namespace

SurfaceIndex::SurfaceIndex(const TriMesh& mesh, IndexBuild build)
    : SurfaceIndex(mesh_vertices(mesh), mesh_triangles(mesh), build) {}

SurfaceIndex::SurfaceIndex(std::vector<Vec3> vertices, std::vector<std::array<std::uint32_t, 3>> triangles,
                           IndexBuild build)
    : impl_(std::make_unique<Impl>()) {
  for (const auto& t : triangles)
    for (std::uint32_t i : t)
      if (i >= vertices.size()) throw std::out_of_range("SurfaceIndex: triangle index out of range");
  impl_->vertices = std::move(vertices);
  impl_->triangles = std::move(triangles);
  Impl& m = *impl_;
  // The coordinates' magnitude sets the float padding. Only vertices of a
  // triangle count: callers pass unreferenced slots (a mesh's deleted
  // vertices) whose values are arbitrary, and one huge value there would
  // pad every radius enough to visit every triangle on every query.
  double scale = 0;
  for (const auto& t : m.triangles)
    for (std::uint32_t i : t)
      for (int k = 0; k < 3; ++k) scale = std::max(scale, std::abs(m.vertices[i][k]));
  m.pad = 1e-6 * scale;
  m.bounds.resize(m.triangles.size());
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    const Vec3 &a = m.vertices[m.triangles[i][0]], &b = m.vertices[m.triangles[i][1]],
               &c = m.vertices[m.triangles[i][2]];
    TriangleBounds& bound = m.bounds[i];
    Vec3 n = OpenMesh::cross(b - a, c - a);
    const double len = n.norm();
    bound.normal = len > 0 ? n / len : Vec3(0, 0, 0);
    bound.offset = -OpenMesh::dot(bound.normal, a);
    bound.center = (a + b + c) / 3;
    bound.radius =
        std::max({(a - bound.center).norm(), (b - bound.center).norm(), (c - bound.center).norm()}) * (1 + 1e-12) +
        1e-12 * scale;
  }
  m.device = shared_device();
  if (!m.device) throw std::runtime_error("Embree: cannot create device");
  rtcRetainDevice(m.device);
  m.scene = rtcNewScene(m.device);
  rtcSetSceneBuildQuality(m.scene,
                          build == IndexBuild::queried_often ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_MEDIUM);
  RTCGeometry geometry = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* points = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                             3 * sizeof(float), m.vertices.size() + 1));
  // Embree boxes are float; round each coordinate outward-safe by using the
  // nearest float and padding the query radius (see query_triangle).
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) points[3 * i + k] = static_cast<float>(m.vertices[i][k]);
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), m.triangles.size()));
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) indices[3 * i + k] = m.triangles[i][k];
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(m.scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(m.scene);
  throw_on_error(m.device, "building the closest-point index");
}

SurfaceIndex::~SurfaceIndex() = default;

SurfacePoint SurfaceIndex::closest(const Vec3& p, double radius_hint) const {
  const double pad = impl_->pad + 1e-6 * std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
  QueryState state{
      &impl_->vertices, &impl_->triangles, &impl_->bounds, p, pad, 1e-3 * pad, std::numeric_limits<double>::infinity(),
      SurfacePoint{}};
  RTCPointQuery query;
  query.x = static_cast<float>(p[0]);
  query.y = static_cast<float>(p[1]);
  query.z = static_cast<float>(p[2]);
  query.time = 0.f;
  // The hint is an upper bound of the distance; pad it like every radius so
  // float rounding of boxes and of the query point cannot lose the answer.
  const double start = std::isfinite(radius_hint) ? radius_hint + pad : std::numeric_limits<double>::infinity();
  query.radius = static_cast<float>(start);
  state.reject2 = start * start;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, query_triangle, &state);
  if (state.best.triangle == UINT32_MAX && std::isfinite(start))
    return closest(p);  // the hint was wrong (not an upper bound): search everything
  return state.best;
}

std::size_t SurfaceIndex::triangle_count() const { return impl_->triangles.size(); }
const Vec3& SurfaceIndex::unit_normal(std::uint32_t triangle) const { return impl_->bounds.at(triangle).normal; }
const std::vector<Vec3>& SurfaceIndex::vertices() const { return impl_->vertices; }
const std::vector<std::array<std::uint32_t, 3>>& SurfaceIndex::triangles() const { return impl_->triangles; }

}  // namespace meshsimp
