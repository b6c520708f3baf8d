// SPDX-License-Identifier: Apache-2.0
// OBJ: the structural check (OpenMesh parses the file after it) and the writer.
#include "mesh/io/formats.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/io/file_bytes.h"

namespace meshsimp::io {

namespace {

// A vt or vn index of a face corner ("" = none): counts from 1, or back from
// the last one read when negative; -1 for none, and for one that refers to a
// vt or vn not (yet) read, counted in `missing` (OpenMesh reads such a file;
// the corner simply has no texture coordinate or normal).
int obj_sub_index(const std::string& path, std::size_t line_no, const std::string& corner, const std::string& text,
                  std::size_t count, const char* what, std::size_t* missing) {
  if (text.empty()) return -1;
  const bool negative = text[0] == '-';
  std::uint64_t index = 0;
  const std::string at = path + ": line " + std::to_string(line_no) + ": face corner '" + shown_token(corner) + "'";
  if (!token_to_u64(negative ? text.substr(1) : text, &index) || index == 0)
    throw InputError(at + ": '" + shown_token(text) + "' is not a " + what + " index");
  if (index > count) {
    ++*missing;
    return -1;
  }
  return static_cast<int>(negative ? count - index : index - 1);
}

}  // namespace

Precheck check_obj(const std::string& path, const std::string& bytes) {
  Precheck out;
  Precheck::Obj& obj = out.obj;
  std::size_t pos = 0, line_no = 0;
  // Largest positive vertex index of any face and its line: checked once the
  // vertex count is known (OpenMesh accepts faces before their vertices).
  std::uint64_t max_index = 0;
  std::size_t max_index_line = 0;
  int material = -1;
  std::size_t missing_uv = 0, missing_normal = 0;
  // The first vt and vn with a value that is not a finite number: the
  // geometry is still good, but the file's texture coordinates (normals)
  // are not, and are dropped as a whole.
  std::string bad_uv, bad_normal;
  std::vector<std::size_t> uv_lines, normal_lines;  // offsets, hidden from OpenMesh when one is bad
  bool groups = false, smoothing = false, other_elements = false;
  std::vector<int> corner_v;  // per corner, 0-based (negative ones resolved), for the attribute path
  while (pos < bytes.size()) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) eol = bytes.size();
    std::size_t b = pos;
    pos = eol + 1;
    ++line_no;
    // The keyword ends at any white space, as OpenMesh's `stream >> keyword`
    // sees it: "f\r1 2 3" is a face to OpenMesh, and one it asserts on when
    // its corners do not parse, so every such line must be checked here.
    const auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
    while (b < eol && space(bytes[b])) ++b;
    std::size_t k = b;
    while (k < eol && !space(bytes[k])) ++k;
    const std::string keyword = bytes.substr(b, k - b);
    const auto words = [&]() { return split_words(bytes.substr(k, eol - k)); };
    if (keyword.size() == 6 && lowercase(keyword) == "mtllib") {
      out.hidden_lines.push_back(b);
      const std::string rest = bytes.substr(k, eol - k);
      const std::size_t first = rest.find_first_not_of(" \t\r\f\v");
      if (first != std::string::npos)
        out.attributes.material_libraries.push_back(rest.substr(first, rest.find_last_not_of(" \t\r\f\v") + 1 - first));
      continue;
    }
    if (keyword == "usemtl") {
      const std::vector<std::string> w = words();
      const std::string name = w.empty() ? "" : w[0];
      auto& names = out.attributes.materials;
      auto it = std::find(names.begin(), names.end(), name);
      material = static_cast<int>(it - names.begin());
      if (it == names.end()) names.push_back(name);
      obj.any = true;
      continue;
    }
    if (keyword == "vt" || keyword == "vn") {
      const std::vector<std::string> w = words();
      double c[3] = {0, 0, 0};
      const int need = keyword == "vt" ? 1 : 3;
      std::string& bad = keyword == "vt" ? bad_uv : bad_normal;
      (keyword == "vt" ? uv_lines : normal_lines).push_back(b);
      for (int i = 0; i < std::min<int>(3, static_cast<int>(w.size())); ++i)
        if ((!token_to_double(w[i], &c[i]) || !std::isfinite(c[i])) && bad.empty())
          bad = "line " + std::to_string(line_no) + ": " + keyword + " value '" + shown_token(w[i]) +
                "' is not a finite number";
      if (static_cast<int>(w.size()) < need)
        throw InputError(path + ": line " + std::to_string(line_no) + ": " + keyword + " has too few values");
      if (keyword == "vt")
        obj.uvs.push_back({c[0], c[1]});
      else
        obj.normals.push_back(Vec3(c[0], c[1], c[2]));
      obj.any = true;
      continue;
    }
    if (keyword == "o" || keyword == "g") groups = true;
    if (keyword == "s") smoothing = true;
    if (keyword == "l" || keyword == "p" || keyword == "curv" || keyword == "surf") other_elements = true;
    if (k - b != 1) continue;
    if (bytes[b] == 'f') {
      ++out.text_faces;
      out.starts.push_back(corner_v.size());
      obj.face_material.push_back(material);
      // Each corner is v, v/vt, v//vn or v/vt/vn; v counts from 1, or back
      // from the last vertex read when negative. OpenMesh turns indices that
      // do not parse or overflow into other vertices; refuse them here.
      for (const std::string& corner : split_words(bytes.substr(b + 1, eol - b - 1))) {
        const std::size_t slash = corner.find('/');
        const std::string v = corner.substr(0, slash);
        const bool negative = !v.empty() && v[0] == '-';
        std::uint64_t index = 0;
        const std::string at =
            path + ": line " + std::to_string(line_no) + ": face corner '" + shown_token(corner) + "'";
        if (!token_to_u64(negative ? v.substr(1) : v, &index)) throw InputError(at + " is not a vertex index");
        if (index == 0) throw InputError(at + ": vertex index 0 (OBJ indices count from 1)");
        if (negative && index > out.positions.size())
          throw InputError(at + " refers back " + std::to_string(index) + " vertices but only " +
                           std::to_string(out.positions.size()) + " precede it");
        if (!negative && index > max_index) {
          max_index = index;
          max_index_line = line_no;
        }
        corner_v.push_back(static_cast<int>(negative ? out.positions.size() - index : index - 1));
        std::string uv, normal;
        if (slash != std::string::npos) {
          const std::size_t slash2 = corner.find('/', slash + 1);
          uv = corner.substr(slash + 1, slash2 == std::string::npos ? std::string::npos : slash2 - slash - 1);
          if (slash2 != std::string::npos) normal = corner.substr(slash2 + 1);
        }
        obj.corner_uv.push_back(obj_sub_index(path, line_no, corner, uv, obj.uvs.size(), "texture coordinate", &missing_uv));
        obj.corner_normal.push_back(obj_sub_index(path, line_no, corner, normal, obj.normals.size(), "normal", &missing_normal));
      }
    } else if (bytes[b] == 'v') {
      const std::vector<std::string> w = split_words(bytes.substr(b + 1, eol - b - 1));
      Vec3 p;
      for (int c = 0; c < 3; ++c)
        if (c >= static_cast<int>(w.size()) || !token_to_double(w[c], &p[c]))
          throw InputError(path + ": line " + std::to_string(line_no) + ": vertex " +
                           std::to_string(out.positions.size()) +
                           " (counting from 0) has no three numeric coordinates");
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        throw_non_finite(path, out.positions.size(), p);
      // `v x y z r g b` (MeshLab, ZBrush): a colour per vertex.
      Vec3 color(0, 0, 0);
      bool has_color = w.size() == 6 || w.size() == 7;
      for (int c = 0; has_color && c < 3; ++c)
        has_color = token_to_double(w[w.size() - 3 + c], &color[c]) && std::isfinite(color[c]);
      if (has_color) {
        obj.colors.resize(out.positions.size(), Vec3(0, 0, 0));
        obj.colors.push_back(color);
        if (color.max() > 1) obj.colors_255 = true;
        obj.any = true;
      }
      out.positions.push_back(p);
    }
  }
  if (max_index > out.positions.size())
    throw InputError(path + ": line " + std::to_string(max_index_line) + ": face refers to vertex " +
                     std::to_string(max_index - 1) + " (counting from 0; " + std::to_string(max_index) +
                     " in the file) but the file has only " + std::to_string(out.positions.size()) + " vertices");
  if (!obj.colors.empty()) obj.colors.resize(out.positions.size(), Vec3(0, 0, 0));
  // One bad vt (vn) drops them all, named, and their lines are hidden from OpenMesh.
  auto drop_all = [&](const std::string& bad, auto& values, std::vector<int>& corners, std::size_t& missing,
                      const std::vector<std::size_t>& lines, const std::string& what) {
    if (bad.empty()) return;
    values.clear();
    std::fill(corners.begin(), corners.end(), -1);
    missing = 0;
    out.attributes.dropped.push_back(what + " (" + bad + ")");
    out.hidden_lines.insert(out.hidden_lines.end(), lines.begin(), lines.end());
  };
  drop_all(bad_uv, obj.uvs, obj.corner_uv, missing_uv, uv_lines, "texture coordinates");
  drop_all(bad_normal, obj.normals, obj.corner_normal, missing_normal, normal_lines, "normals");
  if (missing_uv > 0)
    out.attributes.dropped.push_back(std::to_string(missing_uv) + " face corners' texture coordinates (no such vt)");
  if (missing_normal > 0)
    out.attributes.dropped.push_back(std::to_string(missing_normal) + " face corners' normals (no such vn)");
  if (groups) out.attributes.dropped.push_back("OBJ groups (o/g)");
  if (smoothing) out.attributes.dropped.push_back("OBJ smoothing groups (s)");
  if (other_elements) out.attributes.dropped.push_back("OBJ points, lines, curves or surfaces (p/l/curv/surf)");
  if (obj.any) {
    out.corners = std::move(corner_v);
  } else {
    out.starts.clear();
    obj = Precheck::Obj();
  }
  return out;
}

void write_obj(Sink& out, const TriMesh& mesh, const LiveMesh& live, const MeshAttributes* attributes) {
  const MeshAttributes* a = attributes && !attributes->empty() ? attributes : nullptr;
  if (!a) {
    for (int v : live.vertices) {
      const Vec3& p = mesh.point(OpenMesh::VertexHandle(v));
      out.printf_line("v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
    }
    for (const auto& t : live.faces) out.printf_line("f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
    return;
  }
  // Positions joined (a cut mesh's copies), colours on the `v` line in
  // [0, 1]; one vt and vn per mesh vertex (each copy has its own); faces
  // grouped by material in their order; the same mtllib lines as read.
  const Welded welded = weld_copies(live, a);
  for (const std::string& library : a->material_libraries) out.text("mtllib " + library + "\n");
  const int red = a->find(AttributeRole::red), green = a->find(AttributeRole::green),
            blue = a->find(AttributeRole::blue);
  const bool color = red >= 0 && green >= 0 && blue >= 0;
  for (const int first : welded.first) {
    const int v = live.vertices[first];
    const Vec3& p = mesh.point(OpenMesh::VertexHandle(v));
    out.printf_line("v %.17g %.17g %.17g", p[0], p[1], p[2]);
    if (color) out.printf_line(" %.6g %.6g %.6g", a->unit_color(red, v), a->unit_color(green, v), a->unit_color(blue, v));
    out.text("\n");
  }
  const int tu = a->find(AttributeRole::tex_u), tv = a->find(AttributeRole::tex_v);
  const int nx = a->find(AttributeRole::normal_x), ny = a->find(AttributeRole::normal_y),
            nz = a->find(AttributeRole::normal_z);
  const bool uv = tu >= 0 && tv >= 0, normal = nx >= 0 && ny >= 0 && nz >= 0;
  if (uv)
    for (int v : live.vertices) out.printf_line("vt %.9g %.9g\n", a->vertex[tu].values[v], a->vertex[tv].values[v]);
  if (normal)
    for (int v : live.vertices)
      out.printf_line("vn %.9g %.9g %.9g\n", a->vertex[nx].values[v], a->vertex[ny].values[v], a->vertex[nz].values[v]);
  std::vector<std::size_t> order(live.faces.size());
  for (std::size_t f = 0; f < order.size(); ++f) order[f] = f;
  const auto material = [&](std::size_t f) { return a->material.empty() ? -1 : a->material[live.vertices[live.faces[f][0]]]; };
  if (!a->material.empty())
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return material(x) < material(y); });
  int current = -1;
  for (const std::size_t f : order) {
    const int m = material(f);
    if (m != current && m >= 0) out.text("usemtl " + a->materials[m] + "\n");
    current = m;
    out.text("f");
    for (int c = 0; c < 3; ++c) {
      const int i = live.faces[f][c];
      const int p = welded.position_of[i] + 1;
      if (uv && normal)
        out.printf_line(" %d/%d/%d", p, i + 1, i + 1);
      else if (uv)
        out.printf_line(" %d/%d", p, i + 1);
      else if (normal)
        out.printf_line(" %d//%d", p, i + 1);
      else
        out.printf_line(" %d", p);
    }
    out.text("\n");
  }
}

}  // namespace meshsimp::io
