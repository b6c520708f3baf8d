// SPDX-License-Identifier: Apache-2.0
// The pieces a seam round reads, copied once into a scratch file.
//
// A round reads every piece once per cut pass (one per k-d level) and once
// per cell near it: on dragon_s1 in 5,000-face regions, 14,000 reads of 728
// pieces. From the job store every read opens, verifies and inflates an HDF5
// file (about 0.3 ms for a 300-face piece); from here it is one pread of the
// piece's raw arrays. The job store stays what a resumed run trusts: pieces
// enter the cache from a verified read or from the computation that wrote
// them, and the cache lives only as long as the process (an unnamed file,
// O_TMPFILE or unlinked at once, so a killed run leaves nothing behind; like
// the partitioner's scratch files it carries no checksum of its own).
// Memory: one offset and count per piece; the data stay on disk (page cache).
#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "stitch/seam_rounds.h"
#include "storage/job_store.h"

namespace meshsimp {

class PieceCache {
 public:
  // An empty cache of `count` pieces whose scratch file lives in
  // `directory` (the job directory: same disk as the pieces). OutputError
  // when the file cannot be created.
  PieceCache(const std::string& directory, std::size_t count);
  ~PieceCache();
  PieceCache(const PieceCache&) = delete;
  PieceCache& operator=(const PieceCache&) = delete;

  // Stores piece `i` (each once; from any thread). OutputError on a full disk.
  void put(std::size_t i, const MeshPiece& piece);
  // Piece `i` as put (from any thread); logic_error when it was not put.
  MeshPiece get(std::size_t i) const;

  std::size_t count() const { return blocks_.size(); }
  std::size_t faces(std::size_t i) const;
  std::size_t total_faces() const;

 private:
  struct Block {
    std::uint64_t offset = 0, bytes = 0;
    std::uint64_t vertices = 0, faces = 0, stats_bytes = 0;
    bool stored = false;
    bool cut = false;  // the piece has `position` and `wedge`
  };
  std::string directory_;
  int fd_ = -1;
  mutable std::mutex mutex_;
  std::vector<Block> blocks_;
  std::uint64_t end_ = 0;
};

// Every piece of `pieces`, read once in index order (the first failing
// load's error propagates, as from a serial pass), in a new cache.
std::shared_ptr<PieceCache> cache_pieces(const PieceSource& pieces, const std::string& directory);
// The cache's pieces as a source (which keeps the cache alive).
PieceSource cached_pieces(std::shared_ptr<const PieceCache> cache);

}  // namespace meshsimp
