// SPDX-License-Identifier: Apache-2.0
#include "stitch/write_pieces.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <vector>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"

namespace meshsimp {

namespace {

// The ids present, and each one's rank among them.
class IdRanks {
 public:
  void add(std::uint64_t id) {
    const std::size_t word = static_cast<std::size_t>(id >> 6);
    if (word >= bits_.size()) bits_.resize(std::max(word + 1, bits_.size() * 3 / 2), 0);
    bits_[word] |= std::uint64_t(1) << (id & 63);
  }
  // Counts per 8 words; after the last add.
  void index() {
    bits_.resize((bits_.size() + 7) / 8 * 8, 0);
    block_.assign(bits_.size() / 8 + 1, 0);
    for (std::size_t b = 0; b + 1 < block_.size(); ++b) {
      std::uint64_t n = 0;
      for (std::size_t w = 8 * b; w < 8 * b + 8; ++w) n += static_cast<std::uint64_t>(__builtin_popcountll(bits_[w]));
      block_[b + 1] = block_[b] + n;
    }
  }
  std::uint64_t size() const { return block_.back(); }
  std::uint64_t rank(std::uint64_t id) const {
    const std::size_t word = static_cast<std::size_t>(id >> 6);
    std::uint64_t n = block_[word / 8];
    for (std::size_t w = word / 8 * 8; w < word; ++w) n += static_cast<std::uint64_t>(__builtin_popcountll(bits_[w]));
    const std::uint64_t below = (id & 63) ? bits_[word] << (64 - (id & 63)) : 0;
    return n + static_cast<std::uint64_t>(__builtin_popcountll(below));
  }

 private:
  std::vector<std::uint64_t> bits_, block_;
};

void put_le(std::vector<char>& out, const void* value, std::size_t n) {
  // The file is little-endian; so are the hosts this builds for (x86-64, aarch64).
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "write_pieces_ply writes host bytes");
  const char* p = static_cast<const char*>(value);
  out.insert(out.end(), p, p + n);
}

class File {
 public:
  File(const std::string& shown, const std::string& tmp) : shown_(shown) {
    fd_ = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0) throw OutputError(shown + ": cannot create: " + std::strerror(errno));
  }
  ~File() {
    if (fd_ >= 0) ::close(fd_);
  }
  void write_at(std::uint64_t offset, const char* data, std::size_t n) {
    for (std::size_t done = 0; done < n;) {
      const ssize_t k = ::pwrite(fd_, data + done, n - done, static_cast<off_t>(offset + done));
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) throw OutputError(shown_ + ": cannot write: " + std::strerror(k < 0 ? errno : ENOSPC));
      done += static_cast<std::size_t>(k);
    }
  }
  void close() {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) throw OutputError(shown_ + ": cannot write: " + std::strerror(errno));
  }

 private:
  std::string shown_;
  int fd_ = -1;
};

// The vertices of `p` its faces use (the in-memory path drops the others).
std::vector<char> used_vertices(const MeshPiece& p) {
  std::vector<char> used(p.vertex_count(), 0);
  for (std::uint32_t v : p.triangles) used[v] = 1;
  return used;
}

IdRanks rank_ids(const PieceSource& pieces, WrittenPieces* out) {
  IdRanks ranks;
  for (std::size_t i = 0; i < pieces.count; ++i) {
    const MeshPiece p = pieces.load(i);
    const std::vector<char> used = used_vertices(p);
    for (std::size_t v = 0; v < p.vertex_count(); ++v)
      if (used[v]) ranks.add(p.ids[v]);
    out->faces += p.face_count();
    out->most_faces_held = std::max(out->most_faces_held, p.face_count());
  }
  ranks.index();
  out->vertices = static_cast<std::size_t>(ranks.size());
  return ranks;
}

}  // namespace

WrittenPieces count_pieces(const PieceSource& pieces) {
  WrittenPieces out;
  rank_ids(pieces, &out);
  return out;
}

WrittenPieces write_pieces_ply(const PieceSource& pieces, const std::string& path, std::size_t buffer_vertices) {
  WrittenPieces out;
  const IdRanks ranks = rank_ids(pieces, &out);
  if (out.vertices > static_cast<std::size_t>(INT32_MAX))
    throw OutputError(path + ": " + std::to_string(out.vertices) + " vertices do not fit PLY's int vertex indices");
  // write_ply's header for a binary PLY of double coordinates and no attributes.
  const std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by meshsimp\nelement vertex " +
                             std::to_string(out.vertices) +
                             "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                             std::to_string(out.faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
  constexpr std::size_t kVertexBytes = 24, kFaceBytes = 13;
  const std::uint64_t faces_at = header.size() + kVertexBytes * static_cast<std::uint64_t>(out.vertices);
  write_file_atomically(path, [&](const std::string& tmp) {
    File file(path, tmp);
    file.write_at(0, header.data(), header.size());
    struct Placed {
      std::uint64_t rank;
      double p[3];
    };
    std::vector<Placed> buffer;
    buffer.reserve(std::max<std::size_t>(buffer_vertices, 1));
    std::vector<char> run;
    // Sorted by place, the buffer's positions go out in runs of consecutive
    // places (a shared vertex is in several pieces, at one position).
    const auto flush = [&] {
      std::sort(buffer.begin(), buffer.end(), [](const Placed& a, const Placed& b) { return a.rank < b.rank; });
      for (std::size_t k = 0; k < buffer.size();) {
        run.clear();
        const std::uint64_t first = buffer[k].rank;
        std::uint64_t next = first;
        for (; k < buffer.size() && buffer[k].rank <= next; ++k)
          if (buffer[k].rank == next) put_le(run, buffer[k].p, kVertexBytes), ++next;
        file.write_at(header.size() + kVertexBytes * first, run.data(), run.size());
      }
      buffer.clear();
    };
    std::vector<char> faces;
    std::uint64_t faces_written = 0;
    for (std::size_t i = 0; i < pieces.count; ++i) {
      const MeshPiece p = pieces.load(i);
      const std::vector<char> used = used_vertices(p);
      std::vector<std::int32_t> place(p.vertex_count());
      for (std::size_t v = 0; v < p.vertex_count(); ++v) {
        if (!used[v]) continue;
        const std::uint64_t r = ranks.rank(p.ids[v]);
        place[v] = static_cast<std::int32_t>(r);
        buffer.push_back({r, {p.positions[3 * v], p.positions[3 * v + 1], p.positions[3 * v + 2]}});
        if (buffer.size() >= buffer_vertices) flush();
      }
      faces.clear();
      for (std::size_t f = 0; f < p.face_count(); ++f) {
        faces.push_back(3);
        for (int c = 0; c < 3; ++c) put_le(faces, &place[p.triangles[3 * f + c]], 4);
      }
      file.write_at(faces_at + kFaceBytes * faces_written, faces.data(), faces.size());
      faces_written += p.face_count();
    }
    flush();
    file.close();
  });
  return out;
}

}  // namespace meshsimp
