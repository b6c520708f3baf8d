// SPDX-License-Identifier: Apache-2.0
#include "storage/hdf5_io.h"

#include <fcntl.h>
#include <hdf5.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>

#include "mesh/errors.h"
#include "storage/content_hash.h"

namespace meshsimp {

namespace {

std::mutex& h5_mutex() {
  static std::mutex m;
  return m;
}

// Silences HDF5's default error printing once per process: a corrupt file is
// an expected event here and gets our own message.
void quiet_hdf5() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

std::string directory_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
}

// HDF5 does not pass errno through; a near-empty file system is the usual
// cause of a failed write, so say so when it is the case.
[[noreturn]] void write_failed(const std::string& path, const std::string& what) {
  struct statvfs fs {};
  std::string reason;
  if (::statvfs(directory_of(path).c_str(), &fs) == 0 &&
      static_cast<unsigned long long>(fs.f_bavail) * fs.f_frsize < (4ull << 20))
    reason = ": no space left on device (free some space and re-run the command; finished work is kept)";
  else
    reason = ": write failed (disk full or not writable?)";
  throw OutputError(path + ": cannot write " + what + reason);
}

template <class T>
hid_t mem_type();
template <>
hid_t mem_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t mem_type<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}
template <>
hid_t mem_type<std::uint32_t>() {
  return H5T_NATIVE_UINT32;
}
template <>
hid_t mem_type<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}

// File types are fixed little-endian so files are the same on every host.
template <class T>
hid_t file_type();
template <>
hid_t file_type<double>() {
  return H5T_IEEE_F64LE;
}
template <>
hid_t file_type<std::uint64_t>() {
  return H5T_STD_U64LE;
}
template <>
hid_t file_type<std::uint32_t>() {
  return H5T_STD_U32LE;
}
template <>
hid_t file_type<std::uint8_t>() {
  return H5T_STD_U8LE;
}

// The checksum trailer: magic, then the image's content hash, little-endian.
constexpr char kTrailerMagic[8] = {'M', 'S', 'H', 'S', 'T', 'O', 'R', 'E'};
constexpr std::size_t kTrailerSize = 16;

void append_trailer(std::vector<char>& image) {
  const std::uint64_t hash = content_hash(image.data(), image.size());
  image.insert(image.end(), kTrailerMagic, kTrailerMagic + 8);
  for (int b = 0; b < 8; ++b) image.push_back(static_cast<char>((hash >> (8 * b)) & 0xff));
}

std::vector<char> read_whole_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw StoreCorrupt(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw StoreCorrupt(path + ": not a regular file");
  }
  std::vector<char> data(static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::read(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : 0;
      ::close(fd);
      throw StoreCorrupt(path + ": cannot read" + (err ? std::string(": ") + std::strerror(err) : " (truncated)"));
    }
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return data;
}

// The image without its trailer, or StoreCorrupt when the trailer is missing
// or the hash does not match.
void verify_trailer(const std::string& path, std::vector<char>& data) {
  if (data.size() < kTrailerSize || std::memcmp(data.data() + data.size() - kTrailerSize, kTrailerMagic, 8) != 0)
    throw StoreCorrupt(path + ": damaged or not a job file of this meshsimp (no checksum trailer)");
  std::uint64_t stored = 0;
  for (int b = 7; b >= 0; --b) stored = (stored << 8) | static_cast<unsigned char>(data[data.size() - 8 + b]);
  data.resize(data.size() - kTrailerSize);
  if (content_hash(data.data(), data.size()) != stored)
    throw StoreCorrupt(path + ": damaged (its checksum does not match its contents)");
}

struct Closer {
  hid_t id;
  herr_t (*fn)(hid_t);
  ~Closer() {
    if (id >= 0) fn(id);
  }
};

}  // namespace

H5File::H5File(long long id, std::string path, bool writable) : id_(id), path_(std::move(path)), writable_(writable) {}

H5File::H5File(H5File&& o) noexcept : id_(o.id_), path_(std::move(o.path_)), writable_(o.writable_) { o.id_ = -1; }

H5File& H5File::operator=(H5File&& o) noexcept {
  if (this != &o) {
    if (id_ >= 0) {
      std::lock_guard<std::mutex> lock(h5_mutex());
      H5Fclose(id_);
    }
    id_ = o.id_;
    path_ = std::move(o.path_);
    writable_ = o.writable_;
    o.id_ = -1;
  }
  return *this;
}

H5File::~H5File() {
  if (id_ >= 0) {
    std::lock_guard<std::mutex> lock(h5_mutex());
    H5Fclose(id_);
  }
}

// Files are built in memory (HDF5's core driver, no backing store) and
// written with plain POSIX calls on close: a full disk then fails one write()
// with ENOSPC instead of failing inside HDF5, whose half-flushed file handles
// are not safe to close afterwards (the library crashed at exit in testing).
// Store files are region-sized, so the image fits in memory.
H5File H5File::create(const std::string& path) {
  quiet_hdf5();
  std::lock_guard<std::mutex> lock(h5_mutex());
  Closer fapl{H5Pcreate(H5P_FILE_ACCESS), H5Pclose};
  if (fapl.id < 0 || H5Pset_fapl_core(fapl.id, 1 << 20, 0) < 0) throw OutputError(path + ": cannot set up HDF5");
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id);
  if (id < 0) throw OutputError(path + ": cannot create an HDF5 file image");
  return H5File(id, path, true);
}

H5File H5File::open(const std::string& path) {
  quiet_hdf5();
  std::vector<char> image = read_whole_file(path);
  verify_trailer(path, image);
  std::lock_guard<std::mutex> lock(h5_mutex());
  // The core driver opens the image from memory (H5Pset_file_image copies
  // it). The name must not exist, or HDF5 refuses ("file already exists"),
  // and must be unique among open files: nothing can exist below /dev/null.
  static std::atomic<unsigned long long> opened{0};
  const std::string name = "/dev/null/meshsimp-image-" + std::to_string(++opened);
  Closer fapl{H5Pcreate(H5P_FILE_ACCESS), H5Pclose};
  if (fapl.id < 0 || H5Pset_fapl_core(fapl.id, 1 << 20, 0) < 0 ||
      H5Pset_file_image(fapl.id, image.data(), image.size()) < 0)
    throw StoreCorrupt(path + ": cannot set up HDF5 to read the file");
  const hid_t id = H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl.id);
  if (id < 0) throw StoreCorrupt(path + ": not an HDF5 file");
  return H5File(id, path, false);
}

H5File H5File::open_legacy(const std::string& path) {
  quiet_hdf5();
  const std::vector<char> data = read_whole_file(path);
  if (data.size() >= kTrailerSize && std::memcmp(data.data() + data.size() - kTrailerSize, kTrailerMagic, 8) == 0)
    throw StoreCorrupt(path + ": damaged (its checksum does not match its contents)");
  std::lock_guard<std::mutex> lock(h5_mutex());
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw StoreCorrupt(path + ": missing, truncated or not an HDF5 file");
  return H5File(id, path, false);
}

void H5File::close() {
  if (id_ < 0) return;
  std::vector<char> image;
  {
    std::lock_guard<std::mutex> lock(h5_mutex());
    bool ok = true;
    if (writable_) {
      ok = H5Fflush(id_, H5F_SCOPE_LOCAL) >= 0;
      const ssize_t size = ok ? H5Fget_file_image(id_, nullptr, 0) : -1;
      ok = size > 0;
      if (ok) {
        image.resize(static_cast<std::size_t>(size));
        ok = H5Fget_file_image(id_, image.data(), image.size()) == size;
      }
    }
    ok = H5Fclose(id_) >= 0 && ok;
    id_ = -1;
    if (!ok && writable_) throw OutputError(path_ + ": cannot build the HDF5 file image");
    if (!ok) throw StoreCorrupt(path_ + ": error closing the file");
  }
  if (!writable_) return;
  append_trailer(image);
  const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw OutputError(path_ + ": cannot create: " + std::strerror(errno));
  std::size_t done = 0;
  while (done < image.size()) {
    const ssize_t n = ::write(fd, image.data() + done, image.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw OutputError(path_ + ": cannot write: " + std::strerror(err) +
                        (err == ENOSPC ? " (free some space and re-run the command; finished work is kept)" : ""));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) throw OutputError(path_ + ": cannot write: " + std::strerror(errno));
}

template <class T>
void H5File::write(const std::string& name, const std::vector<T>& data, std::size_t cols) {
  std::lock_guard<std::mutex> lock(h5_mutex());
  const hsize_t rows = cols ? data.size() / cols : 0;
  const hsize_t dims[2] = {rows, cols};
  const hsize_t maxdims[2] = {H5S_UNLIMITED, cols};
  // ~256 KiB chunks: big enough for deflate, small enough that a damaged
  // chunk is found without reading the whole dataset twice.
  const hsize_t chunk_rows =
      std::max<hsize_t>(1, std::min<hsize_t>(std::max<hsize_t>(rows, 1), (256 << 10) / (sizeof(T) * cols)));
  const hsize_t chunk[2] = {chunk_rows, cols};
  Closer space{H5Screate_simple(2, dims, maxdims), H5Sclose};
  Closer plist{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
  if (space.id < 0 || plist.id < 0 || H5Pset_chunk(plist.id, 2, chunk) < 0 || H5Pset_shuffle(plist.id) < 0 ||
      H5Pset_deflate(plist.id, 1) < 0 || H5Pset_fletcher32(plist.id) < 0)
    throw OutputError(path_ + ": cannot set up dataset " + name);
  // Filters run in the order added on write and in reverse on read, so the
  // checksum covers the compressed bytes and is verified before inflating.
  Closer set{H5Dcreate2(id_, name.c_str(), file_type<T>(), space.id, H5P_DEFAULT, plist.id, H5P_DEFAULT), H5Dclose};
  if (set.id < 0) write_failed(path_, "dataset " + name);
  if (rows > 0 && H5Dwrite(set.id, mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    write_failed(path_, "dataset " + name);
}

template <class T>
std::vector<T> H5File::read(const std::string& name, std::size_t cols) const {
  std::lock_guard<std::mutex> lock(h5_mutex());
  Closer set{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (set.id < 0) throw StoreCorrupt(path_ + ": dataset " + name + " is missing");
  Closer space{H5Dget_space(set.id), H5Sclose};
  hsize_t dims[2] = {0, 0};
  if (space.id < 0 || H5Sget_simple_extent_ndims(space.id) != 2 ||
      H5Sget_simple_extent_dims(space.id, dims, nullptr) != 2 || dims[1] != cols)
    throw StoreCorrupt(path_ + ": dataset " + name + " has the wrong shape");
  std::vector<T> data(static_cast<std::size_t>(dims[0] * dims[1]));
  if (!data.empty() && H5Dread(set.id, mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw StoreCorrupt(path_ + ": dataset " + name + " is damaged (checksum or decompression failed)");
  return data;
}

template void H5File::write<double>(const std::string&, const std::vector<double>&, std::size_t);
template void H5File::write<std::uint64_t>(const std::string&, const std::vector<std::uint64_t>&, std::size_t);
template void H5File::write<std::uint32_t>(const std::string&, const std::vector<std::uint32_t>&, std::size_t);
template void H5File::write<std::uint8_t>(const std::string&, const std::vector<std::uint8_t>&, std::size_t);
template std::vector<double> H5File::read<double>(const std::string&, std::size_t) const;
template std::vector<std::uint64_t> H5File::read<std::uint64_t>(const std::string&, std::size_t) const;
template std::vector<std::uint32_t> H5File::read<std::uint32_t>(const std::string&, std::size_t) const;
template std::vector<std::uint8_t> H5File::read<std::uint8_t>(const std::string&, std::size_t) const;

namespace {

void write_attr(hid_t file, const std::string& path, const std::string& name, hid_t ftype, hid_t mtype,
                const void* value) {
  Closer space{H5Screate(H5S_SCALAR), H5Sclose};
  Closer attr{H5Acreate2(file, name.c_str(), ftype, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (attr.id < 0 || H5Awrite(attr.id, mtype, value) < 0) write_failed(path, "attribute " + name);
}

hid_t open_attr(hid_t file, const std::string& path, const std::string& name) {
  if (H5Aexists(file, name.c_str()) <= 0) throw StoreCorrupt(path + ": attribute " + name + " is missing");
  const hid_t attr = H5Aopen(file, name.c_str(), H5P_DEFAULT);
  if (attr < 0) throw StoreCorrupt(path + ": attribute " + name + " is unreadable");
  return attr;
}

}  // namespace

void H5File::set_attr(const std::string& name, const std::string& value) {
  std::lock_guard<std::mutex> lock(h5_mutex());
  Closer type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, std::max<std::size_t>(1, value.size()));
  H5Tset_strpad(type.id, H5T_STR_NULLPAD);
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  write_attr(id_, path_, name, type.id, type.id, padded.data());
}

void H5File::set_attr(const std::string& name, std::uint64_t value) {
  std::lock_guard<std::mutex> lock(h5_mutex());
  write_attr(id_, path_, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value);
}

void H5File::set_attr(const std::string& name, double value) {
  std::lock_guard<std::mutex> lock(h5_mutex());
  write_attr(id_, path_, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

bool H5File::has_attr(const std::string& name) const {
  std::lock_guard<std::mutex> lock(h5_mutex());
  return H5Aexists(id_, name.c_str()) > 0;
}

std::string H5File::attr_string(const std::string& name) const {
  std::lock_guard<std::mutex> lock(h5_mutex());
  Closer attr{open_attr(id_, path_, name), H5Aclose};
  Closer type{H5Aget_type(attr.id), H5Tclose};
  if (H5Tget_class(type.id) != H5T_STRING || H5Tis_variable_str(type.id) > 0)
    throw StoreCorrupt(path_ + ": attribute " + name + " is not a string");
  const std::size_t size = H5Tget_size(type.id);
  std::string value(size, '\0');
  if (H5Aread(attr.id, type.id, value.data()) < 0) throw StoreCorrupt(path_ + ": attribute " + name + " is unreadable");
  value.resize(std::strlen(value.c_str()));
  return value;
}

std::uint64_t H5File::attr_u64(const std::string& name) const {
  std::lock_guard<std::mutex> lock(h5_mutex());
  Closer attr{open_attr(id_, path_, name), H5Aclose};
  std::uint64_t value = 0;
  if (H5Aread(attr.id, H5T_NATIVE_UINT64, &value) < 0)
    throw StoreCorrupt(path_ + ": attribute " + name + " is unreadable");
  return value;
}

double H5File::attr_double(const std::string& name) const {
  std::lock_guard<std::mutex> lock(h5_mutex());
  Closer attr{open_attr(id_, path_, name), H5Aclose};
  double value = 0;
  if (H5Aread(attr.id, H5T_NATIVE_DOUBLE, &value) < 0)
    throw StoreCorrupt(path_ + ": attribute " + name + " is unreadable");
  return value;
}

}  // namespace meshsimp
