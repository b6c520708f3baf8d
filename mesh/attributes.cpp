// SPDX-License-Identifier: Apache-2.0
#include "mesh/attributes.h"

#include <algorithm>
#include <cmath>

namespace meshsimp {

int MeshAttributes::find(AttributeRole role) const {
  for (std::size_t i = 0; i < vertex.size(); ++i)
    if (vertex[i].role == role) return static_cast<int>(i);
  return -1;
}

double MeshAttributes::unit_color(int property, std::size_t v) const {
  const VertexProperty& p = vertex[property];
  return p.values[v] / type_unit(p.type);
}

const char* role_kind(AttributeRole role) {
  switch (role) {
    case AttributeRole::red:
    case AttributeRole::green:
    case AttributeRole::blue:
    case AttributeRole::alpha:
      return "colour";
    case AttributeRole::normal_x:
    case AttributeRole::normal_y:
    case AttributeRole::normal_z:
      return "normal";
    case AttributeRole::tex_u:
    case AttributeRole::tex_v:
      return "texture coordinate";
    default:
      return "scalar";
  }
}

AttributeRole attribute_role(const std::string& name) {
  if (name == "red" || name == "diffuse_red" || name == "r") return AttributeRole::red;
  if (name == "green" || name == "diffuse_green" || name == "g") return AttributeRole::green;
  if (name == "blue" || name == "diffuse_blue" || name == "b") return AttributeRole::blue;
  if (name == "alpha" || name == "diffuse_alpha" || name == "a") return AttributeRole::alpha;
  if (name == "nx" || name == "normal_x") return AttributeRole::normal_x;
  if (name == "ny" || name == "normal_y") return AttributeRole::normal_y;
  if (name == "nz" || name == "normal_z") return AttributeRole::normal_z;
  if (name == "texture_u" || name == "u" || name == "s" || name == "texture_s") return AttributeRole::tex_u;
  if (name == "texture_v" || name == "v" || name == "t" || name == "texture_t") return AttributeRole::tex_v;
  return AttributeRole::scalar;
}

double type_unit(const std::string& type) {
  if (type == "uchar" || type == "uint8") return 255;
  if (type == "char" || type == "int8") return 127;
  if (type == "ushort" || type == "uint16") return 65535;
  if (type == "short" || type == "int16") return 32767;
  if (type == "uint" || type == "uint32") return 4294967295.0;
  if (type == "int" || type == "int32") return 2147483647.0;
  return 1;
}

double clamp_to_type(const std::string& type, double value) {
  if (type == "float" || type == "float32") return static_cast<double>(static_cast<float>(value));
  if (type == "double" || type == "float64") return value;
  const double hi = type_unit(type);
  const bool is_signed = type == "char" || type == "int8" || type == "short" || type == "int16" || type == "int" ||
                         type == "int32";
  const double lo = is_signed ? -hi - 1 : 0;
  return std::clamp(std::nearbyint(value), lo, hi);
}

}  // namespace meshsimp
