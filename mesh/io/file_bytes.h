// SPDX-License-Identifier: Apache-2.0
// The bytes of a mesh file: its format by extension, loading, gunzip.
#pragma once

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

// The whole file. Throws InputError.
std::string load_file(const std::string& path);
// The inflated bytes of gzip data `in` (concatenated members too). Throws InputError.
std::string gunzip(const std::string& path, const std::string& in);

}  // namespace meshsimp::io
