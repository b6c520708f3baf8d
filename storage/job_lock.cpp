// SPDX-License-Identifier: Apache-2.0
#include "storage/job_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "mesh/errors.h"
#include "storage/job_store.h"

namespace meshsimp {
namespace {

// A shared stage holds the exclusive lock for the moment it sweeps temporary
// files (below), and flock's exclusive-to-shared conversion is not atomic:
// side-by-side shared stages (MPI ranks, array tasks) meet those moments, so
// a shared lock retries for up to 3 s before it reports a conflict. A
// partition holds its exclusive lock far longer than that.
constexpr int kSharedLockAttempts = 300;
constexpr useconds_t kSharedLockWaitMicroseconds = 10000;

int take_shared(int fd) {  // 0, or the errno of the last attempt
  for (int attempt = 0;; ++attempt) {
    if (::flock(fd, LOCK_SH | LOCK_NB) == 0) return 0;
    if (errno != EWOULDBLOCK || attempt + 1 == kSharedLockAttempts) return errno;
    ::usleep(kSharedLockWaitMicroseconds);
  }
}

}  // namespace

JobLock::JobLock(const std::string& dir, Mode mode) {
  struct stat st {};
  if (mode == Mode::shared && ::stat((dir + "/manifest.h5").c_str(), &st) != 0) return;
  const std::string path = dir + "/lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0 && (errno == EACCES || errno == EROFS) && mode == Mode::shared) {
    // A read-only job directory can still be stitched from or finished:
    // flock works on a read-only descriptor. Without a lock file, none can
    // be made, so no partition can run there either.
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0 && errno == ENOENT) return;
  }
  if (fd_ < 0) throw OutputError(path + ": cannot create the job lock file: " + std::strerror(errno));
  // Alone in the directory (an exclusive lock granted), the temporary files
  // of killed runs are removed; a shared lock is then taken in its place.
  int err = 0;
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) {
    remove_temporary_files(dir);
    if (mode == Mode::exclusive || (err = take_shared(fd_)) == 0) return;
  } else {
    err = errno;
    if (mode == Mode::shared && err == EWOULDBLOCK && (err = take_shared(fd_)) == 0) return;
  }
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
