// SPDX-License-Identifier: Apache-2.0
#include "stitch/piece_cache.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "mesh/errors.h"

namespace meshsimp {

namespace {

// A file nobody else can open, gone when the process ends: in `directory`,
// else (a read-only job directory can still be finished) in the temporary
// directory.
int unnamed_file(const std::string& directory) {
  const std::string tmp = std::filesystem::temp_directory_path().string();
  int err = 0;
  for (const std::string& where : {directory, tmp}) {
#ifdef O_TMPFILE
    const int fd = ::open(where.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
    if (fd >= 0) return fd;
#endif
    std::string name = where + "/.piece-cache-XXXXXX";  // file systems without O_TMPFILE
    const int named = ::mkostemp(name.data(), O_CLOEXEC);
    if (named >= 0) {
      ::unlink(name.c_str());
      return named;
    }
    if (!err) err = errno;
  }
  throw OutputError(directory + ": cannot create the seam rounds' scratch file (nor in " + tmp +
                    "): " + std::strerror(err));
}

template <class T>
void append(std::vector<char>& out, const std::vector<T>& v) {
  const char* p = reinterpret_cast<const char*>(v.data());
  out.insert(out.end(), p, p + v.size() * sizeof(T));
}

template <class T>
void take(const char*& p, std::vector<T>& v, std::size_t n) {
  v.resize(n);
  std::memcpy(v.data(), p, n * sizeof(T));
  p += n * sizeof(T);
}

}  // namespace

PieceCache::PieceCache(const std::string& directory, std::size_t count)
    : directory_(directory), fd_(unnamed_file(directory)), blocks_(count) {}

PieceCache::~PieceCache() {
  if (fd_ >= 0) ::close(fd_);
}

void PieceCache::put(std::size_t i, const MeshPiece& piece) {
  const std::string stats = piece.stats.dump();
  std::vector<char> data;
  data.reserve(piece.positions.size() * 8 + piece.ids.size() * 9 + piece.triangles.size() * 4 + stats.size());
  append(data, piece.positions);
  append(data, piece.ids);
  append(data, piece.frozen);
  append(data, piece.triangles);
  append(data, piece.position);  // a cut job's wedge fields (empty otherwise)
  append(data, piece.wedge);
  data.insert(data.end(), stats.begin(), stats.end());
  Block b;
  b.cut = !piece.position.empty();
  b.bytes = data.size();
  b.vertices = piece.vertex_count();
  b.faces = piece.face_count();
  b.stats_bytes = stats.size();
  b.stored = true;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (blocks_.at(i).stored) throw std::logic_error("piece cache: piece " + std::to_string(i) + " put twice");
    b.offset = end_;
    end_ += b.bytes;
  }
  for (std::size_t done = 0; done < data.size();) {
    const ssize_t n = ::pwrite(fd_, data.data() + done, data.size() - done, static_cast<off_t>(b.offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      throw OutputError(directory_ + ": cannot write the seam rounds' scratch file: " + std::strerror(err) +
                        (err == ENOSPC ? " (free some space and re-run; finished files are kept)" : ""));
    }
    done += static_cast<std::size_t>(n);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  blocks_[i] = b;
}

MeshPiece PieceCache::get(std::size_t i) const {
  Block b;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    b = blocks_.at(i);
  }
  if (!b.stored) throw std::logic_error("piece cache: piece " + std::to_string(i) + " was never stored");
  std::vector<char> data(b.bytes);
  for (std::size_t done = 0; done < data.size();) {
    const ssize_t n = ::pread(fd_, data.data() + done, data.size() - done, static_cast<off_t>(b.offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw OutputError(directory_ + ": cannot read back the seam rounds' scratch file: " +
                        (n < 0 ? std::strerror(errno) : "it is shorter than written"));
    done += static_cast<std::size_t>(n);
  }
  MeshPiece p;
  const char* at = data.data();
  take(at, p.positions, 3 * b.vertices);
  take(at, p.ids, b.vertices);
  take(at, p.frozen, b.vertices);
  take(at, p.triangles, 3 * b.faces);
  if (b.cut) {
    take(at, p.position, b.vertices);
    take(at, p.wedge, b.vertices);
  }
  p.stats = nlohmann::json::parse(at, at + b.stats_bytes);
  return p;
}

std::size_t PieceCache::faces(std::size_t i) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return blocks_.at(i).faces;
}

std::size_t PieceCache::total_faces() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t n = 0;
  for (const Block& b : blocks_) n += b.faces;
  return n;
}

std::shared_ptr<PieceCache> cache_pieces(const PieceSource& pieces, const std::string& directory) {
  auto cache = std::make_shared<PieceCache>(directory, pieces.count);
  for (std::size_t i = 0; i < pieces.count; ++i) cache->put(i, pieces.load(i));
  return cache;
}

PieceSource cached_pieces(std::shared_ptr<const PieceCache> cache) {
  const std::size_t count = cache->count();
  return {count, [cache = std::move(cache)](std::size_t i) { return cache->get(i); }};
}

}  // namespace meshsimp
