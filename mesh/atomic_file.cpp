// SPDX-License-Identifier: Apache-2.0
#include "mesh/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "mesh/errors.h"

namespace meshsimp {

namespace {
std::string temporary_sibling(const std::string& path) { return path + ".tmp-" + std::to_string(::getpid()); }
}  // namespace

void write_file_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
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
