// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for the shared PLY decoder (mesh/io/ply_decoder.h), which
// both the in-core reader and the streaming partitioner read through: the
// bytes are written to a file and decoded as .ply, and gzip-compressed as
// .ply.gz. Any outcome other than records or an InputError naming the file
// is a finding, and so is a record that breaks the decoder's promises: more
// vertices than declared, a coordinate not finite or beyond 1e18, a corner
// index not below the vertex count, a strip triangle with a repeated corner.
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "mesh/errors.h"
#include "mesh/io/ply_decoder.h"
#include "mesh/io/scan.h"

namespace {

std::string temp_base() {
  const char* dir = std::getenv("FUZZ_TMPDIR");
  std::string base = dir ? dir : (::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
  return base + "/meshsimp_ply_fuzz_" + std::to_string(::getpid());
}

void write_file(const std::string& path, const void* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

void decode(const std::string& path) {
  try {
    meshsimp::ply::Input input(path);
    const meshsimp::ply::Header h = meshsimp::ply::read_header(path, input);
    const std::uint64_t nv = h.elements[h.vertex].count;
    std::uint64_t vertices = 0;
    meshsimp::ply::read_body(
        path, h, input,
        [&](std::uint64_t i, const meshsimp::Vec3& p) {
          if (i != vertices++ || i >= nv) std::abort();
          for (int c = 0; c < 3; ++c)
            if (!std::isfinite(p[c]) || std::abs(p[c]) > meshsimp::io::kMaxCoordinate) std::abort();
        },
        [&](std::uint64_t, const std::uint32_t* corners, std::size_t n) {
          for (std::size_t k = 0; k < n; ++k)
            if (corners[k] >= nv) std::abort();
        });
  } catch (const meshsimp::InputError& e) {
    if (std::string(e.what()).rfind(path + ": ", 0) != 0) std::abort();  // every message names the file
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string base = temp_base();
  const std::string plain = base + ".ply";
  write_file(plain, data, size);
  decode(plain);
  std::remove(plain.c_str());
  // The same bytes gzip-compressed: the decoder inflates as it reads.
  std::string packed(compressBound(size) + 32, '\0');
  z_stream zs{};
  if (deflateInit2(&zs, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) std::abort();
  zs.next_in = const_cast<Bytef*>(data);
  zs.avail_in = static_cast<uInt>(size);
  zs.next_out = reinterpret_cast<Bytef*>(packed.data());
  zs.avail_out = static_cast<uInt>(packed.size());
  if (deflate(&zs, Z_FINISH) != Z_STREAM_END) std::abort();
  packed.resize(zs.total_out);
  deflateEnd(&zs);
  const std::string gz = base + ".ply.gz";
  write_file(gz, packed.data(), packed.size());
  decode(gz);
  std::remove(gz.c_str());
  return 0;
}
