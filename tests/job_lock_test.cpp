// SPDX-License-Identifier: Apache-2.0
// The job directory lock (storage/job_lock.h): partition is exclusive, the
// other stages shared; a conflict is an InputError naming the directory, and
// the CLI refuses with exit 3 instead of rewriting a job under another process.
#include "storage/job_lock.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "mesh/errors.h"
#include "tests/support/cli_runner.h"

namespace meshsimp {
namespace {

using test::run_meshsimp;
using test::scratch_path;

std::string job_dir(const std::string& name) {
  const std::string dir = scratch_path(name);
  std::system(("rm -rf '" + dir + "'").c_str());
  ::mkdir(dir.c_str(), 0777);
  std::ofstream(dir + "/manifest.h5") << "stand-in";  // shared locks need a job directory
  return dir;
}

TEST(JobLock, ExclusiveExcludesEveryoneSharedExcludesOnlyExclusive) {
  const std::string dir = job_dir("lock_modes");
  {
    const JobLock exclusive(dir, JobLock::Mode::exclusive);
    EXPECT_THROW(JobLock(dir, JobLock::Mode::exclusive), InputError);
    EXPECT_THROW(JobLock(dir, JobLock::Mode::shared), InputError);
  }
  {
    const JobLock a(dir, JobLock::Mode::shared);
    const JobLock b(dir, JobLock::Mode::shared);  // region workers side by side
    try {
      const JobLock c(dir, JobLock::Mode::exclusive);
      ADD_FAILURE() << "exclusive lock granted under shared ones";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(dir + ": another meshsimp process is working in this job directory"),
                std::string::npos)
          << e.what();
    }
  }
  const JobLock again(dir, JobLock::Mode::exclusive);  // released by the destructors
}

// Another shared stage sweeping the directory holds the exclusive lock for a
// moment: a shared lock waits for it instead of failing (cluster.mpi_runner
// failed now and then with "another meshsimp process is partitioning").
TEST(JobLock, SharedLockWaitsOutABriefExclusiveHolder) {
  const std::string dir = job_dir("lock_brief");
  const int other = ::open((dir + "/lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  ASSERT_GE(other, 0);
  ASSERT_EQ(::flock(other, LOCK_EX | LOCK_NB), 0);  // its own open file: another holder
  std::thread release([other] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ::close(other);
  });
  EXPECT_NO_THROW(JobLock(dir, JobLock::Mode::shared));
  release.join();
}

TEST(JobLock, SharedLockOnANonJobDirectoryLeavesNoFile) {
  const std::string dir = scratch_path("lock_not_a_job");
  std::system(("rm -rf '" + dir + "'").c_str());
  ::mkdir(dir.c_str(), 0777);
  { const JobLock lock(dir, JobLock::Mode::shared); }
  EXPECT_FALSE(test::file_exists(dir + "/lock"));
}

TEST(JobLock, CliRefusesToPartitionALockedJob) {
  const std::string dir = job_dir("lock_cli");
  const JobLock held(dir, JobLock::Mode::shared);  // as if a region worker were running
  const test::RunResult r = run_meshsimp("job partition '" + std::string(MESHSIMP_TEST_DATA) + "/fandisk.off' '" + dir +
                                         "' --ratio 0.1 --region-faces 1500 -q");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find(dir + ": another meshsimp process is working in this job directory"), std::string::npos)
      << r.err;
  std::ifstream manifest(dir + "/manifest.h5");
  std::string content((std::istreambuf_iterator<char>(manifest)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "stand-in");  // untouched
}

}  // namespace
}  // namespace meshsimp
