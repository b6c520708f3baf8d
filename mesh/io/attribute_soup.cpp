// SPDX-License-Identifier: Apache-2.0
// The readers' attributes made per soup vertex, then per mesh vertex
// (mesh/attributes.h): an OBJ's wedges cut, properties following the
// reader's vertex removal and non-manifold copies.
#include "mesh/io/attribute_soup.h"

#include <algorithm>
#include <map>
#include <tuple>
#include <unordered_map>

namespace meshsimp::io {

void build_obj_wedges(const Precheck& check, SoupImporter* soup, MeshAttributes* out) {
  const Precheck::Obj& obj = check.obj;
  const std::vector<Vec3>& positions = check.positions;
  const bool cut = !obj.uvs.empty() || !out->materials.empty();
  bool any_uv = false, any_normal = false;
  for (const int t : obj.corner_uv) any_uv = any_uv || t >= 0;
  for (const int n : obj.corner_normal) any_normal = any_normal || n >= 0;
  // One soup vertex per (position, texture coordinate, material) when cut,
  // per position otherwise; numbered in order of first use, positions no
  // face uses after them (the reader drops them).
  std::map<std::tuple<int, int, int>, int> wedge_of;
  std::vector<int> wedge_position, wedge_uv, wedge_material;
  std::vector<Vec3> wedge_normal;
  std::vector<int> corners(check.corners.size());
  std::vector<int> plain(positions.size(), -1);
  for (std::size_t f = 0; f < check.starts.size(); ++f) {
    const std::size_t b = check.starts[f], e = f + 1 < check.starts.size() ? check.starts[f + 1] : check.corners.size();
    const int material = obj.face_material[f];
    for (std::size_t c = b; c < e; ++c) {
      const int v = check.corners[c];
      const int uv = obj.corner_uv[c];
      int w;
      if (cut) {
        auto [it, fresh] = wedge_of.try_emplace({v, uv, material}, static_cast<int>(wedge_position.size()));
        w = it->second;
        if (fresh) {
          wedge_position.push_back(v), wedge_uv.push_back(uv), wedge_material.push_back(material);
          wedge_normal.push_back(Vec3(0, 0, 0));
        }
      } else {
        if (plain[v] < 0) {
          plain[v] = static_cast<int>(wedge_position.size());
          wedge_position.push_back(v), wedge_uv.push_back(-1), wedge_material.push_back(material);
          wedge_normal.push_back(Vec3(0, 0, 0));
        }
        w = plain[v];
      }
      corners[c] = w;
      // A wedge's normal: the mean of its corners' (a hard edge within a
      // chart is smoothed; see docs/attributes.md).
      if (obj.corner_normal[c] >= 0) wedge_normal[w] += obj.normals[obj.corner_normal[c]];
    }
  }
  const std::size_t n = wedge_position.size();
  soup->points.resize(n);
  for (std::size_t w = 0; w < n; ++w) soup->points[w] = positions[wedge_position[w]];
  soup->corners = std::move(corners);
  soup->starts = check.starts;
  // Properties already read per file position (a PLY's vertex properties):
  // each wedge takes its position's.
  for (VertexProperty& p : out->vertex) {
    std::vector<double> per_wedge(n);
    for (std::size_t w = 0; w < n; ++w) per_wedge[w] = p.values[wedge_position[w]];
    p.values = std::move(per_wedge);
  }
  if (!obj.colors.empty()) {
    const char* type = obj.colors_255 ? "uchar" : "float";
    const AttributeRole roles[3] = {AttributeRole::red, AttributeRole::green, AttributeRole::blue};
    const char* names[3] = {"red", "green", "blue"};
    for (int c = 0; c < 3; ++c) {
      VertexProperty p{names[c], type, roles[c], std::vector<double>(n)};
      for (std::size_t w = 0; w < n; ++w) p.values[w] = clamp_to_type(type, obj.colors[wedge_position[w]][c]);
      out->vertex.push_back(std::move(p));
    }
  }
  if (any_normal) {
    const AttributeRole roles[3] = {AttributeRole::normal_x, AttributeRole::normal_y, AttributeRole::normal_z};
    const char* names[3] = {"nx", "ny", "nz"};
    for (auto& v : wedge_normal) {
      const double len = v.norm();
      if (len > 0) v /= len;
    }
    for (int c = 0; c < 3; ++c) {
      VertexProperty p{names[c], "float", roles[c], std::vector<double>(n)};
      for (std::size_t w = 0; w < n; ++w) p.values[w] = clamp_to_type("float", wedge_normal[w][c]);
      out->vertex.push_back(std::move(p));
    }
  }
  if (any_uv) {
    VertexProperty u{"texture_u", "float", AttributeRole::tex_u, std::vector<double>(n)};
    VertexProperty v{"texture_v", "float", AttributeRole::tex_v, std::vector<double>(n)};
    for (std::size_t w = 0; w < n; ++w)
      if (wedge_uv[w] >= 0)
        u.values[w] = clamp_to_type("float", obj.uvs[wedge_uv[w]][0]),
        v.values[w] = clamp_to_type("float", obj.uvs[wedge_uv[w]][1]);
    out->vertex.push_back(std::move(u));
    out->vertex.push_back(std::move(v));
  }
  if (cut) out->position.assign(wedge_position.begin(), wedge_position.end());
  if (!out->materials.empty()) out->material.assign(wedge_material.begin(), wedge_material.end());
}

void join_welded_positions(const std::vector<int>& welded_to, MeshAttributes* a) {
  if (!a->cut() || welded_to.empty()) return;
  std::unordered_map<std::uint32_t, std::uint32_t> parent;
  const auto root = [&](std::uint32_t x) {
    for (auto it = parent.find(x); it != parent.end() && it->second != x; it = parent.find(x)) x = it->second;
    return x;
  };
  for (std::size_t i = 0; i < welded_to.size(); ++i) {
    if (welded_to[i] == static_cast<int>(i)) continue;
    const std::uint32_t p = root(a->position[i]), q = root(a->position[welded_to[i]]);
    if (p != q) parent[std::max(p, q)] = std::min(p, q), parent.try_emplace(std::min(p, q), std::min(p, q));
  }
  if (parent.empty()) return;
  for (std::uint32_t& p : a->position) p = root(p);
}

void attributes_per_mesh_vertex(const std::vector<std::uint32_t>& source, MeshAttributes* a) {
  for (VertexProperty& p : a->vertex) {
    std::vector<double> values(source.size());
    for (std::size_t v = 0; v < source.size(); ++v) values[v] = p.values[source[v]];
    p.values = std::move(values);
  }
  if (a->cut()) {
    std::vector<std::uint32_t> position(source.size());
    for (std::size_t v = 0; v < source.size(); ++v) position[v] = a->position[source[v]];
    a->position = std::move(position);
  }
  if (!a->material.empty()) {
    std::vector<std::int32_t> material(source.size());
    for (std::size_t v = 0; v < source.size(); ++v) material[v] = a->material[source[v]];
    a->material = std::move(material);
  }
}

}  // namespace meshsimp::io
