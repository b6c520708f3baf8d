// SPDX-License-Identifier: Apache-2.0
// What a scan carries besides positions and faces: per-vertex properties
// (colour, normal, texture coordinates, scalars such as quality), and for a
// textured OBJ its wedges and materials. Beside a TriMesh, indexed by vertex
// handle index; filled by read_mesh, written by write_mesh, carried through a
// simplification by transfer_attributes (distance/transfer_attributes.h).
//
// Texture wedges (one position, several texture coordinates, or faces of
// several materials at one position): the reader cuts the mesh there, one
// mesh vertex per (position, texture coordinate, material), so each vertex
// has one value of every property; `position` names the file position each
// vertex is a copy of, and the writers join the copies again. While
// simplifying, the copies of a position collapse together, along the seam
// (local_simplify/simplify_attributes.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace meshsimp {

enum class AttributeRole { scalar, red, green, blue, alpha, normal_x, normal_y, normal_z, tex_u, tex_v };

struct VertexProperty {
  std::string name;  // as the file names it: red, diffuse_red, nx, quality, texture_u, s, ...
  std::string type;  // PLY scalar type it is written as: uchar, ushort, short, int, uint, float, double, ...
  AttributeRole role = AttributeRole::scalar;
  std::vector<double> values;  // one per mesh vertex, in the file's units (uchar colours 0..255)
};

struct MeshAttributes {
  std::vector<VertexProperty> vertex;
  // Texture wedges (see above): empty unless the mesh was cut.
  std::vector<std::uint32_t> position;         // per vertex: the file position it is a copy of
  std::vector<std::int32_t> material;          // per vertex: index into `materials`, -1 none; empty: no materials
  std::vector<std::string> materials;          // usemtl names, in order of first use
  std::vector<std::string> material_libraries;  // mtllib lines' arguments, as written
  std::string source_directory;                 // the input's directory (mtllib paths are relative to it)
  // What the file held that is not carried (e.g. "face property 'flags'"),
  // for the warning and the report's "dropped".
  std::vector<std::string> dropped;

  bool empty() const { return vertex.empty() && position.empty() && material.empty(); }
  bool cut() const { return !position.empty(); }
  // Index of the property with this role, -1 when absent.
  int find(AttributeRole role) const;
  bool has_color() const { return find(AttributeRole::red) >= 0; }
  bool has_normal() const { return find(AttributeRole::normal_x) >= 0; }
  bool has_texcoord() const { return find(AttributeRole::tex_u) >= 0; }
  // The colour channel of vertex v in [0, 1] (integer types scaled by their maximum).
  double unit_color(int property, std::size_t v) const;
};

// "colour", "normal", "texture coordinate" or "scalar".
const char* role_kind(AttributeRole role);
// The role a PLY vertex property name plays.
AttributeRole attribute_role(const std::string& name);
// The largest value of an integer PLY type (uchar 255, ushort 65535, ...); 1 for float types.
double type_unit(const std::string& type);
// A value rounded and clamped to what `type` can hold (floats: unchanged; float: rounded to float).
double clamp_to_type(const std::string& type, double value);

}  // namespace meshsimp
