// SPDX-License-Identifier: Apache-2.0
// Token and byte scanning shared by the format checkers (mesh/io/*_format.cpp),
// and what a check hands back to the reader (Precheck).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "mesh/attributes.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp::io {

bool is_space(char c);
// Text formats (ext ".obj", ".off", ".stl"): line ends and syntax that
// OpenMesh or the checks would misread, rewritten in place to the same
// length (offsets stay): CR line ends of a file without LF (old Mac) become LF; OBJ
// backslash line continuations and comments after data ("f 1 2 3 # note")
// become spaces; an ASCII STL in upper case ("SOLID", "FACET") becomes lower
// case. A binary STL is left alone.
void normalize_text(const std::string& ext, std::string* bytes);
// Parses a whole token as a double (accepts nan/inf so they can be reported).
bool token_to_double(const std::string& token, double* value);
// The same for the n characters at s (need not end in a NUL).
bool chars_to_double(const char* s, std::size_t n, double* value);
bool token_to_u64(const std::string& token, std::uint64_t* value);
std::vector<std::string> split_words(const std::string& line);
// A token from the file as a message shows it: bytes outside printable
// ASCII as \xNN, at most 40 of them.
std::string shown_token(const std::string& token);

std::string describe_point(const Vec3 p);
[[noreturn]] void throw_non_finite(const std::string& path, std::size_t index, const Vec3& p);

// The coordinate range the rest of meshsimp computes in: the closest-point
// index (Embree) holds float copies of the points and squares distances in
// float, which overflows beyond ~1e19 and underflows below ~1e-19 (at 1e30
// queries found no triangle; at 1e-300 no collapse was ever valid). Meshes
// outside are refused with a message instead of being simplified wrongly.
constexpr double kMaxCoordinate = 1e18;
constexpr double kMinExtent = 1e-18;
void check_coordinate_range(const std::string& path, const std::vector<Vec3>& points);
void check_coordinate_range(const std::string& path, std::size_t index, const Vec3& p);
// `extent` is the largest bounding-box side of the used vertices (not the
// diagonal: squaring 1e-300 underflows to 0); 0 (a single point) passes.
void check_extent(const std::string& path, double extent);

std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b);
std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b);

bool host_is_little_endian();
// A T from the bytes at p, byte-reversed first when `swap`.
template <class T>
T read_raw(const char* p, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

// Result of our pass: positions in double when we could take them.
struct Precheck {
  std::vector<Vec3> positions;       // empty: keep OpenMesh's
  bool positions_are_float = false;  // declared float: compare exactly
  std::size_t text_faces = 0;        // OBJ: number of 'f' lines, ASCII STL: facets; to count faces OpenMesh dropped
  // PLY: the faces too (every corner checked against the vertex count); the
  // PLY soup is built from this pass, not by OpenMesh (see read_mesh).
  bool have_faces = false;
  std::vector<int> corners;
  std::vector<std::size_t> starts;
  std::uint64_t trailing_bytes = 0;             // PLY, OFF: after the declared records (ReadReport)
  bool binary = false;                          // STL: binary
  // OBJ: offsets of the lines OpenMesh must not see, blanked to comments
  // (see read_soup): `mtllib` (it would open the file), and every vt (vn)
  // when one is not a finite number (its reader refuses the file then).
  std::vector<std::size_t> hidden_lines;
  // Properties per file vertex (PLY, OFF) and what is not carried; the OBJ
  // pass keeps its attributes below and the reader turns them into these.
  MeshAttributes attributes;
  // OBJ: `v x y z r g b` colours (per position), `vt`, `vn`, and per face
  // corner (parallel to `corners`) the vt and vn index (-1: none), per face
  // its usemtl (-1: none). Filled only when the file has any of them; the
  // faces are then this pass's (have_faces), not OpenMesh's.
  struct Obj {
    bool any = false, colors_255 = false;
    std::vector<Vec3> colors, normals;
    std::vector<std::array<double, 2>> uvs;
    std::vector<int> corner_uv, corner_normal, face_material;
  } obj;
};

}  // namespace meshsimp::io
