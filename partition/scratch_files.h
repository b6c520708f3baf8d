// SPDX-License-Identifier: Apache-2.0
// Scratch files of the streaming passes (the partitioner, streaming
// statistics): a buffered writer, a reader of fixed-size records, and a
// block cache over a file of vertex positions.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp::scratch {


[[noreturn]] inline void scratch_failed(const std::string& path, int err) {
  throw OutputError(path + ": cannot write scratch data: " + std::strerror(err) +
                    (err == ENOSPC ? " (free some space and re-run; the partition restarts)" : ""));
}

// Buffered here, not by stdio: one small record per call, and fwrite's
// locking per call cost more than the copying.
class Writer {
 public:
  explicit Writer(const std::string& path, std::size_t buffer = 1 << 20) : path_(path), buffer_(buffer) {
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) scratch_failed(path, errno);
    std::setvbuf(file_, nullptr, _IONBF, 0);
  }
  ~Writer() {
    if (file_) std::fclose(file_);
  }
  Writer(const Writer&) = delete;
  void put(const void* data, std::size_t n) {
    if (used_ + n > buffer_.size()) {
      flush();
      if (n > buffer_.size()) return write(data, n);
    }
    std::memcpy(buffer_.data() + used_, data, n);
    used_ += n;
  }
  void close() {
    if (!file_) return;
    flush();
    const bool ok = std::fflush(file_) == 0;
    const int err = errno;
    std::fclose(file_);
    file_ = nullptr;
    if (!ok) scratch_failed(path_, err);
  }

 private:
  void write(const void* data, std::size_t n) {
    if (std::fwrite(data, 1, n, file_) != n) scratch_failed(path_, errno);
  }
  void flush() {
    if (used_ > 0) write(buffer_.data(), used_);
    used_ = 0;
  }
  std::string path_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
};

// Sequential reader of fixed-size records.
template <class Record>
class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {
    file_ = std::fopen(path.c_str(), "rb");
    if (!file_) throw OutputError(path + ": cannot reopen scratch file: " + std::strerror(errno));
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  }
  ~Reader() {
    if (file_) std::fclose(file_);
  }
  Reader(const Reader&) = delete;
  // Reads up to buf.size() records; returns how many.
  std::size_t next(std::vector<Record>& buf) {
    const std::size_t n = std::fread(buf.data(), sizeof(Record), buf.size(), file_);
    if (n < buf.size() && std::ferror(file_)) throw OutputError(path_ + ": cannot read scratch file");
    return n;
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

// Random access to the scratch vertex file through an LRU block cache of
// fixed size: input vertex order usually has locality, so a small cache
// serves most face corners without holding every vertex in memory.
class VertexCache {
 public:
  static constexpr std::size_t kBlock = 4096;  // vertices per block

  VertexCache(const std::string& path, std::uint64_t count, std::size_t bytes) : path_(path), count_(count) {
    fd_ = ::open(path.c_str(), O_RDONLY);
    if (fd_ < 0) throw OutputError(path + ": cannot reopen scratch file: " + std::strerror(errno));
    slots_ = std::max<std::size_t>(4, bytes / (kBlock * sizeof(Vec3)));
    data_.resize(slots_ * kBlock);
    block_of_.assign(slots_, UINT64_MAX);
    used_.assign(slots_, 0);
    slot_of_.assign(static_cast<std::size_t>((count + kBlock - 1) / kBlock), kNone);  // 4 bytes per 4096 vertices
  }
  ~VertexCache() {
    if (fd_ >= 0) ::close(fd_);
  }
  VertexCache(const VertexCache&) = delete;

  // Blocks held; a position returned by get() stays valid while fewer than
  // this many other blocks are asked for.
  std::size_t slots() const { return slots_; }
  const Vec3& get(std::uint64_t v) {
    const std::uint64_t block = v / kBlock;
    std::uint32_t slot = slot_of_[block];
    if (slot == kNone) {
      slot = static_cast<std::uint32_t>(victim());
      if (block_of_[slot] != UINT64_MAX) slot_of_[block_of_[slot]] = kNone;
      load(block, slot);
      block_of_[slot] = block;
      slot_of_[block] = slot;
    }
    used_[slot] = ++clock_;
    return data_[slot * kBlock + v % kBlock];
  }

 private:
  std::size_t victim() {
    if (filled_ < slots_) return filled_++;
    return static_cast<std::size_t>(std::min_element(used_.begin(), used_.end()) - used_.begin());
  }
  void load(std::uint64_t block, std::size_t slot) {
    const std::uint64_t first = block * kBlock;
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(kBlock, count_ - first));
    const std::size_t bytes = n * sizeof(Vec3);
    char* out = reinterpret_cast<char*>(&data_[slot * kBlock]);
    std::size_t done = 0;
    while (done < bytes) {
      const ssize_t r = ::pread(fd_, out + done, bytes - done, static_cast<off_t>(first * sizeof(Vec3) + done));
      if (r <= 0) throw OutputError(path_ + ": cannot read scratch file");
      done += static_cast<std::size_t>(r);
    }
  }
  std::string path_;
  std::uint64_t count_;
  int fd_ = -1;
  std::size_t slots_ = 0, filled_ = 0;
  std::vector<Vec3> data_;
  std::vector<std::uint64_t> block_of_, used_;
  std::uint64_t clock_ = 0;
  static constexpr std::uint32_t kNone = UINT32_MAX;
  std::vector<std::uint32_t> slot_of_;  // per block of the file
};

}  // namespace meshsimp::scratch
