// SPDX-License-Identifier: Apache-2.0
#include "storage/job_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "mesh/errors.h"

namespace meshsimp {

JobLock::JobLock(const std::string& dir, Mode mode) {
  struct stat st {};
  if (mode == Mode::shared && ::stat((dir + "/manifest.h5").c_str(), &st) != 0) return;
  const std::string path = dir + "/lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) throw OutputError(path + ": cannot create the job lock file: " + std::strerror(errno));
  if (::flock(fd_, (mode == Mode::exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) == 0) return;
  const int err = errno;
  ::close(fd_);
  fd_ = -1;
  if (err == EWOULDBLOCK)
    throw InputError(dir + ": another meshsimp process is " +
                     (mode == Mode::exclusive ? std::string("working in this job directory")
                                              : std::string("partitioning this job directory")) +
                     "; wait for it to finish (or stop it) and re-run");
  throw OutputError(path + ": cannot lock: " + std::strerror(err));
}

JobLock::~JobLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace meshsimp
