// SPDX-License-Identifier: Apache-2.0
#include "mesh/io/ply_decoder.h"

#include "mesh/io/scan.h"

namespace meshsimp::ply {

using io::host_is_little_endian;
using io::read_raw;

bool scalar_type(const std::string& name, int* size, bool* is_float, bool* is_signed) {
  static const struct {
    const char* name;
    int size;
    bool fl;
    bool sg;
  } types[] = {
      {"char", 1, false, true},  {"int8", 1, false, true},   {"uchar", 1, false, false},  {"uint8", 1, false, false},
      {"short", 2, false, true}, {"int16", 2, false, true},  {"ushort", 2, false, false}, {"uint16", 2, false, false},
      {"int", 4, false, true},   {"int32", 4, false, true},  {"uint", 4, false, false},   {"uint32", 4, false, false},
      {"float", 4, true, true},  {"float32", 4, true, true}, {"double", 8, true, true},   {"float64", 8, true, true}};
  for (const auto& ty : types)
    if (name == ty.name) {
      *size = ty.size;
      *is_float = ty.fl;
      *is_signed = ty.sg;
      return true;
    }
  return false;
}

bool parse_encoding(const std::string& name, Encoding* encoding) {
  if (name == "ascii")
    *encoding = Encoding::kAscii;
  else if (name == "binary_little_endian")
    *encoding = Encoding::kBinaryLE;
  else if (name == "binary_big_endian")
    *encoding = Encoding::kBinaryBE;
  else
    return false;
  return true;
}

bool needs_swap(Encoding encoding) {
  return encoding != Encoding::kAscii && (encoding == Encoding::kBinaryLE) != host_is_little_endian();
}

double decode_scalar(const char* p, int size, bool is_float, bool is_signed, bool swap) {
  if (is_float) return size == 4 ? static_cast<double>(read_raw<float>(p, swap)) : read_raw<double>(p, swap);
  switch (size) {
    case 1:
      return is_signed ? static_cast<double>(static_cast<signed char>(*p))
                       : static_cast<double>(static_cast<unsigned char>(*p));
    case 2:
      return is_signed ? static_cast<double>(read_raw<std::int16_t>(p, swap))
                       : static_cast<double>(read_raw<std::uint16_t>(p, swap));
    case 4:
      return is_signed ? static_cast<double>(read_raw<std::int32_t>(p, swap))
                       : static_cast<double>(read_raw<std::uint32_t>(p, swap));
    default:
      return is_signed ? static_cast<double>(read_raw<std::int64_t>(p, swap))
                       : static_cast<double>(read_raw<std::uint64_t>(p, swap));
  }
}

void find_xyz(const Element& vertex, int* x, int* y, int* z) {
  *x = *y = *z = -1;
  for (std::size_t i = 0; i < vertex.properties.size(); ++i) {
    const Property& p = vertex.properties[i];
    if (p.is_list) continue;
    if (p.name == "x") *x = static_cast<int>(i);
    if (p.name == "y") *y = static_cast<int>(i);
    if (p.name == "z") *z = static_cast<int>(i);
  }
}

}  // namespace meshsimp::ply
