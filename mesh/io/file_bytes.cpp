// SPDX-License-Identifier: Apache-2.0
#include "mesh/io/file_bytes.h"

#include <sys/stat.h>
#include <zlib.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>
#include <vector>

#include "mesh/errors.h"

namespace meshsimp::io {

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

namespace {

// The extension of the last path component, lowercase, "" when none.
std::string extension_of(const std::string& name) {
  const std::size_t slash = name.find_last_of('/');
  const std::size_t dot = name.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lowercase(name.substr(dot));
}

}  // namespace

bool parse_format(const std::string& path, bool allow_gz, Format* format, std::string* shown) {
  std::string ext = extension_of(path);
  std::string stem = path;
  if (ext == ".gz" && allow_gz) {
    format->gz = true;
    stem = path.substr(0, path.size() - 3);
    ext = extension_of(stem);
    *shown = ext.empty() ? ".gz" : ext + ".gz";
  } else {
    *shown = ext;
  }
  format->ext = ext;
  if (!allow_gz && (ext == ".glb" || ext == ".gltf")) return true;  // output only
  return ext == ".ply" || ext == ".obj" || ext == ".off" || ext == ".stl";
}

std::uint64_t regular_file_size(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": cannot open: is a directory");
  // A FIFO without a writer blocks for ever, /dev/zero never ends.
  if (!S_ISREG(st.st_mode))
    throw InputError(path + ": not a regular file (" +
                     (S_ISFIFO(st.st_mode)  ? "a FIFO"
                      : S_ISCHR(st.st_mode) ? "a character device"
                      : S_ISBLK(st.st_mode) ? "a block device"
                                            : "a socket") +
                     "); meshsimp reads mesh files only");
  return static_cast<std::uint64_t>(st.st_size);
}

std::string load_file(const std::string& path) {
  regular_file_size(path);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::string bytes;
  char buffer[1 << 16];
  std::size_t got;
  while ((got = std::fread(buffer, 1, sizeof buffer, f)) > 0) bytes.append(buffer, got);
  const bool failed = std::ferror(f) != 0;
  const int read_errno = errno;
  std::fclose(f);
  if (failed) throw InputError(path + ": cannot read: " + std::strerror(read_errno));
  return bytes;
}

std::string bomb_message(std::uint64_t compressed_bytes) {
  return "gzip data inflates to more than " + std::to_string(kMaxInflateRatio) + " times its compressed size (" +
         std::to_string(compressed_bytes) + " bytes); no mesh compresses like that";
}

std::string gunzip(const std::string& path, const std::string& in) {
  if (in.size() < 2 || static_cast<unsigned char>(in[0]) != 0x1f || static_cast<unsigned char>(in[1]) != 0x8b)
    throw InputError(path + ": not a gzip file (the name ends in .gz)");
  if (in.size() > std::numeric_limits<uInt>::max()) throw InputError(path + ": compressed file too large (over 4 GiB)");
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) throw InputError(path + ": cannot initialise zlib");
  std::string out;
  std::vector<char> buffer(1 << 16);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = static_cast<uInt>(in.size());
  int rc = Z_OK;
  for (;;) {
    zs.next_out = reinterpret_cast<Bytef*>(buffer.data());
    zs.avail_out = static_cast<uInt>(buffer.size());
    rc = inflate(&zs, Z_NO_FLUSH);
    out.append(buffer.data(), buffer.size() - zs.avail_out);
    if (out.size() > kBombFloor && out.size() > kMaxInflateRatio * in.size()) {
      inflateEnd(&zs);
      throw InputError(path + ": " + bomb_message(in.size()));
    }
    if (rc == Z_STREAM_END) {
      if (zs.avail_in == 0) break;
      inflateReset(&zs);  // concatenated gzip members (gzip -c a >> b)
      continue;
    }
    if (rc != Z_OK) break;
    if (zs.avail_in == 0 && zs.avail_out != 0) {  // input exhausted before the end of the stream
      rc = Z_BUF_ERROR;
      break;
    }
  }
  const std::string message = zs.msg ? zs.msg : "";
  inflateEnd(&zs);
  if (rc != Z_STREAM_END) {
    if (rc == Z_BUF_ERROR) throw InputError(path + ": gzip data is truncated");
    if (rc == Z_MEM_ERROR) throw std::bad_alloc();
    throw InputError(path + ": corrupt gzip data" + (message.empty() ? "" : ": " + message));
  }
  return out;
}

}  // namespace meshsimp::io
