// SPDX-License-Identifier: Apache-2.0
// Thin typed wrappers over the HDF5 C API for the job store: one call writes a
// whole 2-D array as a chunked, deflate-compressed, fletcher32-checksummed
// dataset; one call reads it back. Scalar metadata goes into attributes.
//
// Every file carries a checksum over its whole image (a 16-byte trailer after
// the HDF5 image: the magic "MSHSTORE" and storage/content_hash.h's hash of
// the image), verified before HDF5 parses a byte of it: HDF5's own checksums
// (fletcher32 on chunks) leave the metadata unprotected, and a flipped bit in
// a datatype or an attribute read back as a plausible wrong value. A file is
// read whole into memory, verified, and opened from that memory, so what is
// parsed is what was verified.
//
// Every failure throws: StoreCorrupt when an existing file cannot be read or
// fails its checksum (the caller recomputes the file or says which stage to
// re-run), OutputError when a file cannot be written (disk full,
// permissions). HDF5's own error-stack printing is switched off; our
// messages name the file and the dataset.
//
// HDF5 calls from several threads are serialised by one process-wide mutex
// (the library lock of a thread-safe build does the same; the mutex also
// covers non-thread-safe builds).
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesh/errors.h"

namespace meshsimp {

// A store file that exists but cannot be trusted: truncated, not HDF5, a
// checksum mismatch, a missing dataset or attribute, inconsistent sizes, a
// file of another slot or job. An InputError (exit 3) when it reaches the user.
struct StoreCorrupt : InputError {
  using InputError::InputError;
};

class H5File {
 public:
  // Creates (truncates) `path` for writing. Throws OutputError.
  static H5File create(const std::string& path);
  // Opens an existing file read-only after verifying its checksum trailer.
  // Throws StoreCorrupt (also for a missing file).
  static H5File open(const std::string& path);
  // Opens a file of the old layout (no trailer, job format version <= 3),
  // unverified: only to read its format version for the refusal message.
  // A file that ends in the trailer's magic is a current file that failed
  // its check: it is refused (StoreCorrupt) without being parsed, because
  // HDF5 is not safe on damaged bytes (a flipped header made it read freed
  // memory under ASan).
  static H5File open_legacy(const std::string& path);
  H5File(H5File&&) noexcept;
  H5File& operator=(H5File&&) noexcept;
  ~H5File();

  // Flushes and closes; throws OutputError when a write-back fails (a full
  // disk often shows up only here). The destructor closes silently.
  void close();

  // rows x cols arrays, row-major. Element types: double, uint64, uint32, uint8.
  template <class T>
  void write(const std::string& name, const std::vector<T>& data, std::size_t cols);
  template <class T>
  std::vector<T> read(const std::string& name, std::size_t cols) const;

  void set_attr(const std::string& name, const std::string& value);
  void set_attr(const std::string& name, std::uint64_t value);
  void set_attr(const std::string& name, double value);
  std::string attr_string(const std::string& name) const;
  std::uint64_t attr_u64(const std::string& name) const;
  double attr_double(const std::string& name) const;
  bool has_attr(const std::string& name) const;

  const std::string& path() const { return path_; }

 private:
  H5File(long long id, std::string path, bool writable);
  long long id_ = -1;  // hid_t, kept opaque so callers need no HDF5 headers
  std::string path_;
  bool writable_ = false;
};

}  // namespace meshsimp
