// SPDX-License-Identifier: Apache-2.0
// What every format writer shares: a checked output file and the live
// (not deleted) elements of a mesh, renumbered.
#pragma once

#include <algorithm>
#include <array>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "mesh/attributes.h"
#include "mesh/errors.h"
#include "mesh/io/scan.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp::io {

class Sink {
 public:
  Sink(const std::string& path, const std::string& tmp) : path_(path) {
    file_ = std::fopen(tmp.c_str(), "wb");
    if (!file_) throw OutputError(path + ": cannot create: " + std::strerror(errno));
  }
  ~Sink() {
    if (file_) std::fclose(file_);
  }
  void put(const void* data, std::size_t n) {
    if (std::fwrite(data, 1, n, file_) != n) fail();
  }
  void text(const std::string& s) { put(s.data(), s.size()); }
  void printf_line(const char* fmt, ...) __attribute__((format(printf, 2, 3))) {
    va_list args;
    va_start(args, fmt);
    const int n = std::vfprintf(file_, fmt, args);
    va_end(args);
    if (n < 0) fail();
  }
  template <class T>
  void le(T value) {  // little-endian bytes whatever the host
    unsigned char b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    if (!host_is_little_endian()) std::reverse(b, b + sizeof(T));
    put(b, sizeof(T));
  }
  void close() {
    const bool bad = std::ferror(file_) != 0;
    const int rc = std::fclose(file_);
    file_ = nullptr;
    if (bad || rc != 0) fail();
  }

 private:
  [[noreturn]] void fail() { throw OutputError(path_ + ": cannot write: " + std::strerror(errno)); }
  std::string path_;
  std::FILE* file_ = nullptr;
};

// Live vertices and faces, with vertex indices renumbered over live vertices.
struct LiveMesh {
  std::vector<int> vertices;              // handle idx of each written vertex
  std::vector<std::array<int, 3>> faces;  // written indices
};

LiveMesh live_elements(const TriMesh& mesh);

// A cut mesh's copies joined again (MeshAttributes::position): the written
// position of each live vertex, and the live vertex each written position
// takes its coordinates from (its first copy). Uncut: the identity.
struct Welded {
  std::vector<int> position_of;  // per live vertex (index into live.vertices)
  std::vector<int> first;        // per written position: a live vertex index
};
Welded weld_copies(const LiveMesh& live, const MeshAttributes* attributes);

// A value of PLY type `type` (uchar, float, double, ...): binary little-endian or ASCII text.
void put_typed(Sink& out, const std::string& type, double value, bool binary);

}  // namespace meshsimp::io
