// SPDX-License-Identifier: Apache-2.0
// Advisory lock on a job directory (flock on DIR/lock), so that two meshsimp
// processes never rewrite a job under each other. `job partition` (which
// deletes and rewrites region files) holds it exclusively; the stages that
// only add files (region results, stitched.h5, the output) hold it shared, so
// any number of them may run at once (job scripts, MPI ranks) but never
// during a partition. Works on local disks and on NFSv4 (flock is mapped to
// byte-range locks there). The lock goes with the process, also on SIGKILL.
#pragma once

#include <string>

namespace meshsimp {

class JobLock {
 public:
  enum class Mode { shared, exclusive };
  // Throws InputError naming the directory when another process holds the
  // lock in a conflicting mode (it does not wait), OutputError when the lock
  // file cannot be created. A shared lock on a directory without a manifest
  // is a no-op (reading the manifest then fails with its own message), and
  // so is one on a read-only directory without a lock file. Whoever gets
  // the directory to itself removes the temporary files killed runs left
  // (remove_temporary_files).
  JobLock(const std::string& dir, Mode mode);
  ~JobLock();
  JobLock(const JobLock&) = delete;
  JobLock& operator=(const JobLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace meshsimp
