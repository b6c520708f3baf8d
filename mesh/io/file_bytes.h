// SPDX-License-Identifier: Apache-2.0
// The bytes of a mesh file: its format by extension, loading, gunzip.
#pragma once

#include <cstdint>
#include <string>

namespace meshsimp::io {

std::string lowercase(std::string s);

struct Format {
  std::string ext;  // ".ply", ".obj", ".off" or ".stl"
  bool gz = false;
};

// Returns false when the extension is not supported; `shown` is the extension
// to name in the error message.
bool parse_format(const std::string& path, bool allow_gz, Format* format, std::string* shown);

// The size of `path`; throws InputError naming it unless it is a regular
// file (not missing, a directory, a FIFO, a device or a socket).
std::uint64_t regular_file_size(const std::string& path);
// The whole file. Throws InputError.
std::string load_file(const std::string& path);
// Inflating more than kMaxInflateRatio times the compressed size is no mesh
// (PLY compresses 1.5-10x; zeros 1000x): a decompression bomb, refused once
// past kBombFloor inflated bytes, by gunzip and by the PLY decoder.
constexpr std::uint64_t kMaxInflateRatio = 200;
constexpr std::uint64_t kBombFloor = std::uint64_t(16) << 20;
std::string bomb_message(std::uint64_t compressed_bytes);
// The inflated bytes of gzip data `in` (concatenated members too). Throws InputError.
std::string gunzip(const std::string& path, const std::string& in);

}  // namespace meshsimp::io
