// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for meshsimp::read_mesh: the input bytes are written to a
// file on tmpfs and read under each supported name (.ply .obj .off .stl and
// .ply.gz, the last once raw and once gzip-compressed so the PLY parser sees
// the bytes through the gzip path too). Any outcome other than a mesh or an
// InputError is a finding: another exception type aborts (libFuzzer reports
// it as a crash), as do ASan/UBSan reports, timeouts and allocations over
// -malloc_limit_mb (the header's claim must not drive allocation).
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"

namespace {

std::string temp_base() {
  const char* dir = std::getenv("FUZZ_TMPDIR");
  std::string base = dir ? dir : (::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
  return base + "/meshsimp_fuzz_" + std::to_string(::getpid());
}

void write_file(const std::string& path, const void* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

void read_one(const std::string& path) {
  try {
    meshsimp::ReadReport report;
    const meshsimp::TriMesh mesh = meshsimp::read_mesh(path, &report);
    if (mesh.n_faces() == 0) std::abort();  // documented: never an empty mesh
    for (const auto v : mesh.vertices()) {
      const auto& p = mesh.point(v);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) std::abort();
    }
    for (const auto f : mesh.faces()) {
      int corners = 0;
      for (const auto fv : mesh.fv_range(f)) {
        (void)fv;
        ++corners;
      }
      if (corners != 3) std::abort();
    }
  } catch (const meshsimp::InputError& e) {
    const std::string what = e.what();
    if (what.rfind(path + ": ", 0) != 0) std::abort();  // every message names the file
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string base = temp_base();
  for (const char* ext : {".ply", ".obj", ".off", ".stl", ".ply.gz"}) {
    const std::string path = base + ext;
    write_file(path, data, size);
    read_one(path);
    std::remove(path.c_str());
  }
  // The same bytes gzip-compressed, read as .ply.gz.
  uLongf packed_size = compressBound(size) + 32;
  std::string packed(packed_size, '\0');
  z_stream zs{};
  if (deflateInit2(&zs, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) std::abort();
  zs.next_in = const_cast<Bytef*>(data);
  zs.avail_in = static_cast<uInt>(size);
  zs.next_out = reinterpret_cast<Bytef*>(packed.data());
  zs.avail_out = static_cast<uInt>(packed.size());
  if (deflate(&zs, Z_FINISH) != Z_STREAM_END) std::abort();
  packed.resize(zs.total_out);
  deflateEnd(&zs);
  const std::string path = base + "_z.ply.gz";
  write_file(path, packed.data(), packed.size());
  read_one(path);
  std::remove(path.c_str());
  return 0;
}
