// SPDX-License-Identifier: Apache-2.0
// The PLY header's vocabulary and its binary scalars: one decoder for the
// in-core reader (mesh/io/ply.cpp, which checks a file held in memory) and
// the streaming partitioner (partition/ply_stream.cpp, which reads through
// zlib in bounded memory). Each keeps its own header walk: their messages
// for a malformed header differ and are part of the command-line output.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace meshsimp::ply {

enum class Encoding { kAscii, kBinaryLE, kBinaryBE };

struct Property {
  std::string name;
  std::string type_name;  // as written (item type for lists)
  int size = 0;           // scalar type size in bytes (item type for lists)
  bool is_float = false, is_signed = false;
  bool is_list = false;
  int count_size = 0;  // list count type size
  bool count_signed = false;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

// "char", "uchar", ..., "float64": false for an unknown type name.
bool scalar_type(const std::string& name, int* size, bool* is_float, bool* is_signed);
// "ascii", "binary_little_endian", "binary_big_endian": false otherwise.
bool parse_encoding(const std::string& name, Encoding* encoding);
// Whether binary scalars of this encoding need their bytes reversed on this host.
bool needs_swap(Encoding encoding);
// The scalar at p (size bytes), as a double.
double decode_scalar(const char* p, int size, bool is_float, bool is_signed, bool swap);
// Indices of the vertex element's scalar x, y and z properties (-1 if absent;
// the last one of each name).
void find_xyz(const Element& vertex, int* x, int* y, int* z);

}  // namespace meshsimp::ply
