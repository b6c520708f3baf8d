// SPDX-License-Identifier: Apache-2.0
#include "storage/content_hash.h"

#include <algorithm>
#include <cstring>

namespace meshsimp {

namespace {
constexpr std::uint64_t kPrime = 0x100000001b3ull;

std::uint64_t mixed(std::uint64_t h, const unsigned char* word) {
  std::uint64_t x = 0;
  for (int b = 7; b >= 0; --b) x = (x << 8) | word[b];  // little-endian on every host
  h = (h ^ x) * kPrime;
  return h ^ (h >> 29);
}
}  // namespace

void ContentHash::mix(const unsigned char* word) { h_ = mixed(h_, word); }

void ContentHash::add(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  size_ += size;
  if (tail_size_ > 0) {
    const std::size_t take = std::min(size, 8 - tail_size_);
    std::memcpy(tail_ + tail_size_, p, take);
    tail_size_ += take;
    p += take;
    size -= take;
    if (tail_size_ < 8) return;
    mix(tail_);
    tail_size_ = 0;
  }
  for (; size >= 8; p += 8, size -= 8) mix(p);
  std::memcpy(tail_, p, size);
  tail_size_ = size;
}

std::uint64_t ContentHash::value() const {
  std::uint64_t h = h_;
  if (tail_size_ > 0) {
    unsigned char word[8] = {};
    std::memcpy(word, tail_, tail_size_);
    h = mixed(h, word);
  }
  return (h ^ size_) * kPrime;
}

std::uint64_t content_hash(const void* data, std::size_t size) {
  ContentHash h;
  h.add(data, size);
  return h.value();
}

}  // namespace meshsimp
