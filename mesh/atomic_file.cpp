// SPDX-License-Identifier: Apache-2.0
#include "mesh/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <vector>

#include "mesh/errors.h"

namespace meshsimp {

namespace {

// Unique per writer: the process id and a counter, so two threads of one
// process writing the same file (`--region 2 --region 2` once did) never
// share a temporary file.
std::string temporary_sibling(const std::string& path) {
  static std::atomic<unsigned long long> writers{0};
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(++writers);
}

// A symbolic link is written through: the new file replaces the link's
// final target and the link stays (a rename over the link would replace it
// by a plain file).
std::string link_target(std::string path) {
  for (int depth = 0; depth < 40; ++depth) {
    struct stat st {};
    if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return path;
    std::vector<char> buf(PATH_MAX);
    const ssize_t n = ::readlink(path.c_str(), buf.data(), buf.size());
    if (n <= 0) return path;
    std::string target(buf.data(), static_cast<std::size_t>(n));
    const std::size_t slash = path.rfind('/');
    if (target[0] != '/' && slash != std::string::npos) target = path.substr(0, slash + 1) + target;
    path = target;
  }
  return path;
}

}  // namespace

void write_file_atomically(const std::string& link_or_path, const std::function<void(const std::string&)>& write) {
  const std::string path = link_target(link_or_path);
  const std::string tmp = temporary_sibling(path);
  try {
    write(tmp);
    int fd = ::open(tmp.c_str(), O_RDONLY);
    if (fd < 0) throw OutputError(path + ": cannot reopen temporary file " + tmp + ": " + std::strerror(errno));
    const bool synced = ::fsync(fd) == 0;
    const int sync_errno = errno;
    ::close(fd);
    if (!synced) throw OutputError(path + ": cannot flush to disk: " + std::strerror(sync_errno));
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw OutputError(path + ": cannot rename temporary file into place: " + std::strerror(errno));
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

}  // namespace meshsimp
