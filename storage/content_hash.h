// SPDX-License-Identifier: Apache-2.0
// The job store's 64-bit content hash: FNV-1a over 8-byte little-endian words
// with an xor-shift per word (h = (h ^ w) * 0x100000001b3; h ^= h >> 29), the
// zero-padded tail as a last word, the byte count mixed in at the end. Fed in
// pieces of any size; the same bytes give the same hash on every host.
//
// Every step is a bijection of the state (xor with the word, multiply by an
// odd constant, xor-shift), so two inputs of the same length that differ in
// one aligned 8-byte word always hash differently: any single-bit flip of a
// hashed file is detected with certainty, not just with high probability.
// Not cryptographic: it detects damage and mix-ups, not attacks.
#pragma once

#include <cstddef>
#include <cstdint>

namespace meshsimp {

class ContentHash {
 public:
  void add(const void* data, std::size_t size);
  // The hash of everything added; the object is left unchanged.
  std::uint64_t value() const;

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ull;
  std::uint64_t size_ = 0;
  unsigned char tail_[8] = {};  // bytes of an incomplete word
  std::size_t tail_size_ = 0;
  void mix(const unsigned char* word);
};

std::uint64_t content_hash(const void* data, std::size_t size);

}  // namespace meshsimp
