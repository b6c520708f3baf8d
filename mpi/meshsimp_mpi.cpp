// SPDX-License-Identifier: Apache-2.0
// meshsimp-mpi DIR [OUT]: the region stage of a partitioned job (made by
// `meshsimp job partition`) over MPI ranks; with OUT, rank 0 then stitches
// and runs the seam pass. docs/cluster.md shows how to run it.
//
// Rank 0 hands out regions one at a time on request (dynamic: a rank asks
// for the next region when it finished one, so big and small regions even
// out), and works on regions itself in a second thread. Every region is
// computed by job_simplify_regions(dir, {r}), the function behind
// `meshsimp job simplify DIR --region r`, and written by the rank that
// computed it (one writer per file; HDF5 stays serial). Stitch and finish are
// the stage commands' functions too, so the output bytes equal the
// single-process run's; the stitch's region replays (each with its fitting
// pass) and the seam rounds' cell curves (the expensive part of finish) are
// handed out to the ranks the same way (TaskServer). A rank that dies loses
// only its region in flight: results appear by rename, and a rerun skips
// every result that verifies.
//
// Kept out of the core library: only this file includes mpi.h.
#include <malloc.h>
#include <mpi.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "apps/cli.h"
#include "mesh/errors.h"
#include "mesh/openmesh_log.h"
#include "pipeline/pipeline.h"

namespace {

using namespace meshsimp;
using Clock = std::chrono::steady_clock;

constexpr int kTagRequest = 1;      // worker -> 0: JSON {"region", "seconds", "error", "fatal", "code"}
constexpr int kTagAssign = 2;       // 0 -> worker: int64 region, or -1 = no more work
constexpr int kTagTaskRequest = 3;  // worker -> 0: JSON {"done", "seconds", "code", "fatal"}
constexpr int kTagTaskAssign = 4;   // 0 -> worker: a Task; kind kNoMoreWork = none left

// The work rank 0 hands out after the region stage, as 4 doubles (every
// count is exact below 2^53).
enum TaskKind { kNoMoreWork = 0, kStitchRegion = 1, kSeamCellCurve = 2 };
struct Task {
  double kind = kNoMoreWork;
  double a = 0, b = 0, c = 0;  // region, collapses, -; or round, cell, keep_fraction
};
static_assert(sizeof(Task) == 4 * sizeof(double), "sent as 4 doubles");

void perform(const std::string& dir, const Task& t) {
  if (t.kind == kStitchRegion)
    job_stitch_region(dir, static_cast<std::size_t>(t.a), static_cast<std::size_t>(t.b));
  else if (t.kind == kSeamCellCurve)
    job_seam_cell_curve(dir, static_cast<std::size_t>(t.a), static_cast<std::size_t>(t.b), t.c);
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Waits for a request without OpenMPI's busy polling, which would take a core
// from the ranks (and threads) doing the work on a small machine.
void wait_quietly(MPI_Request* request) {
  int done = 0;
  for (;;) {
    MPI_Test(request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

// Rank 0's second thread works in its own malloc arena, which
// cli::keep_freed_memory never trims; the next stage runs on the main thread,
// so without this the two peaks added up (dragon_vrip 1%, -np 2: stitch +
// finish 164 -> 262 MB once the stitch's replays ran in the second thread).
void give_back_thread_memory() { malloc_trim(0); }

// What one attempt at one region gave, as sent to rank 0.
struct RegionOutcome {
  std::int64_t region = -1;
  double seconds = 0;
  std::vector<std::string> errors;  // the region failed (a .error file was written)
  int fatal_code = 0;               // the rank cannot go on (disk full, bad job directory)
  std::string fatal;

  nlohmann::json to_json() const {
    return {{"region", region}, {"seconds", seconds}, {"errors", errors}, {"code", fatal_code}, {"fatal", fatal}};
  }
  static RegionOutcome from_json(const nlohmann::json& j) {
    RegionOutcome o;
    o.region = j.at("region").get<std::int64_t>();
    o.seconds = j.at("seconds").get<double>();
    o.errors = j.at("errors").get<std::vector<std::string>>();
    o.fatal_code = j.at("code").get<int>();
    o.fatal = j.at("fatal").get<std::string>();
    return o;
  }
};

RegionOutcome simplify_one(const std::string& dir, std::int64_t region) {
  RegionOutcome o;
  o.region = region;
  const auto start = Clock::now();
  try {
    const RegionsStage r = job_simplify_regions(dir, {static_cast<std::size_t>(region)});
    o.errors = r.errors;
  } catch (const std::exception& e) {
    o.fatal_code = cli::exit_code_of(e);
    o.fatal = e.what();
  }
  o.seconds = seconds_since(start);
  return o;
}

// Rank 0's bookkeeping, shared by its dispatch loop and its own worker thread.
struct Dispatcher {
  std::mutex mutex;
  std::deque<std::int64_t> queue;
  std::size_t total = 0, finished = 0;
  std::vector<std::string> errors;
  int fatal_code = 0;
  std::string fatal;
  struct PerRank {
    std::size_t regions = 0;
    double busy = 0;
  };
  std::vector<PerRank> ranks;
  bool quiet = false;

  std::int64_t next() {
    std::lock_guard<std::mutex> lock(mutex);
    if (fatal_code != 0 || queue.empty()) return -1;
    const std::int64_t r = queue.front();
    queue.pop_front();
    return r;
  }
  void record(int rank, const RegionOutcome& o) {
    if (o.region < 0) return;
    std::lock_guard<std::mutex> lock(mutex);
    ranks[rank].busy += o.seconds;
    ++ranks[rank].regions;
    ++finished;
    errors.insert(errors.end(), o.errors.begin(), o.errors.end());
    if (o.fatal_code != 0 && fatal_code == 0) {
      fatal_code = o.fatal_code;
      fatal = "rank " + std::to_string(rank) + ", region " + std::to_string(o.region) + ": " + o.fatal;
    }
    std::ostringstream line;
    line << "regions: " << finished << "/" << total << " (region " << o.region << " on rank " << rank << ", "
         << o.seconds << " s" << (o.errors.empty() && o.fatal_code == 0 ? "" : ", FAILED") << ")";
    cli::note(quiet, line.str());
  }
};

struct Args {
  std::string dir, output, report;
  int threads = 0;
  bool quiet = false, overwrite = false;
};

nlohmann::json stage_json(const Dispatcher& d, std::size_t already_done, double seconds, int size) {
  nlohmann::json ranks = nlohmann::json::array();
  for (int r = 0; r < size; ++r)
    ranks.push_back({{"rank", r}, {"regions", d.ranks[r].regions}, {"busy_seconds", d.ranks[r].busy}});
  return {{"regions", d.total + already_done},
          {"already_done", already_done},
          {"computed", d.finished - d.errors.size()},
          {"errors", d.errors},
          {"seconds", seconds},
          {"per_rank", ranks}};
}

// The stitch's region replays (job_stitch's RegionReplays) and the seam
// rounds' cell curves (job_finish's CellCurves) over the ranks: rank 0 hands
// out tasks one at a time to the ranks that ask, and performs tasks itself
// in a second thread. A worker asks once it finished its region stage and
// after every task; its request waits (unanswered) between batches until
// stop() tells it there is no more work.
struct TaskServer {
  std::string dir;
  int size = 1;
  bool quiet = false;
  std::vector<int> idle;  // workers whose request is received and not answered
  bool stopped = false;
  struct PerRank {
    std::size_t tasks = 0;
    double busy = 0;  // seconds
  };

  // Receives one request: `done` whether it reports a task performed (and in
  // `seconds`), the first failure in `code` and `error`. Returns the sender.
  int receive(bool* done, double* seconds, std::string* error, int* code) {
    MPI_Status status;
    for (int flag = 0; !flag;) {
      MPI_Iprobe(MPI_ANY_SOURCE, kTagTaskRequest, MPI_COMM_WORLD, &flag, &status);
      if (!flag) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    int count = 0;
    MPI_Get_count(&status, MPI_CHAR, &count);
    std::vector<char> buffer(static_cast<std::size_t>(count));
    MPI_Recv(buffer.data(), count, MPI_CHAR, status.MPI_SOURCE, kTagTaskRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    const nlohmann::json j = nlohmann::json::parse(buffer.begin(), buffer.end());
    *done = j.at("done").get<bool>();
    *seconds = j.at("seconds").get<double>();
    if (*done) {
      if (j.at("code").get<int>() != 0 && *code == 0)
        *code = j.at("code").get<int>(),
        *error = "rank " + std::to_string(status.MPI_SOURCE) + ": " + j.at("fatal").get<std::string>();
    }
    return status.MPI_SOURCE;
  }

  // Performs every task, anywhere; returns what each rank performed. `what`
  // names a task in the progress notes.
  std::vector<PerRank> run(const std::vector<Task>& tasks, const std::function<std::string(const Task&)>& what) {
    std::vector<PerRank> per_rank(static_cast<std::size_t>(size));
    std::size_t finished = 0;
    std::mutex mutex;
    // Under `mutex`.
    const auto record = [&](int rank, const Task& t, double seconds) {
      ++per_rank[static_cast<std::size_t>(rank)].tasks;
      per_rank[static_cast<std::size_t>(rank)].busy += seconds;
      std::ostringstream line;
      line << ++finished << "/" << tasks.size() << " (" << what(t) << " on rank " << rank << ", " << seconds << " s)";
      cli::note(quiet, line.str());
    };
    std::vector<Task> on_worker(static_cast<std::size_t>(size));  // the task each worker has
    std::size_t next = 0;
    std::string error;
    int code = 0;
    auto take = [&]() -> std::int64_t {
      std::lock_guard<std::mutex> lock(mutex);
      return code == 0 && next < tasks.size() ? static_cast<std::int64_t>(next++) : -1;
    };
    std::thread local([&] {
      for (std::int64_t i; (i = take()) >= 0;) {
        try {
          const auto start = Clock::now();
          perform(dir, tasks[static_cast<std::size_t>(i)]);
          std::lock_guard<std::mutex> lock(mutex);
          record(0, tasks[static_cast<std::size_t>(i)], seconds_since(start));
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mutex);
          if (code == 0) code = cli::exit_code_of(e), error = std::string("rank 0: ") + e.what();
        }
      }
    });
    std::size_t handed = 0, returned = 0;
    for (;;) {
      if (!idle.empty()) {
        const std::int64_t i = take();
        if (i >= 0) {
          MPI_Send(&tasks[static_cast<std::size_t>(i)], 4, MPI_DOUBLE, idle.back(), kTagTaskAssign, MPI_COMM_WORLD);
          on_worker[static_cast<std::size_t>(idle.back())] = tasks[static_cast<std::size_t>(i)];
          idle.pop_back();
          ++handed;
          continue;
        }
      }
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (returned == handed && (next == tasks.size() || code != 0)) break;
      }
      if (static_cast<int>(idle.size()) == size - 1) {  // no rank can send: rank 0's thread has the last tasks
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      bool done = false;
      double seconds = 0;
      std::string e;
      int k = 0;
      const int from = receive(&done, &seconds, &e, &k);
      std::lock_guard<std::mutex> lock(mutex);
      if (done) ++returned, record(from, on_worker[static_cast<std::size_t>(from)], seconds);
      if (k != 0 && code == 0) code = k, error = e;
      idle.push_back(from);
    }
    local.join();
    give_back_thread_memory();
    if (code == cli::kOutputError) throw OutputError(error);
    if (code != 0) throw InputError(error);
    return per_rank;
  }

  // Every worker has one request outstanding (its first, or after its last
  // task): answer each with "no more work".
  void stop() {
    if (stopped) return;
    stopped = true;
    bool done = false;
    double seconds = 0;
    std::string e;
    int k = 0;
    while (static_cast<int>(idle.size()) < size - 1) idle.push_back(receive(&done, &seconds, &e, &k));
    const Task none;
    for (int w : idle) MPI_Send(&none, 4, MPI_DOUBLE, w, kTagTaskAssign, MPI_COMM_WORLD);
    idle.clear();
  }
};

int run_worker_tasks(const Args& a) {
  nlohmann::json last = {{"done", false}, {"seconds", 0}, {"code", 0}, {"fatal", ""}};
  int code = cli::kOk;
  for (;;) {
    const std::string message = last.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, kTagTaskRequest, MPI_COMM_WORLD);
    Task task;
    MPI_Request request;
    MPI_Irecv(&task, 4, MPI_DOUBLE, 0, kTagTaskAssign, MPI_COMM_WORLD, &request);
    wait_quietly(&request);
    if (task.kind == kNoMoreWork) break;
    const auto start = Clock::now();
    last = {{"done", true}, {"code", 0}, {"fatal", ""}};
    try {
      perform(a.dir, task);
    } catch (const std::exception& e) {
      last["code"] = cli::exit_code_of(e);
      last["fatal"] = e.what();
      code = cli::exit_code_of(e);
    }
    last["seconds"] = seconds_since(start);
  }
  return code;
}

int run_rank0(const Args& a, int size) {
  const auto start = Clock::now();
  Dispatcher d;
  d.quiet = a.quiet;
  d.ranks.resize(size);
  std::size_t already_done = 0;
  try {
    if (!a.report.empty()) cli::check_output_path(a.report, a.overwrite, {a.output});
    if (!a.output.empty()) cli::check_output_path(a.output, a.overwrite);
    const Manifest m = read_manifest(a.dir);
    if (m.state != "partitioned")
      throw InputError(a.dir + ": the partition did not finish; run `meshsimp job partition` first");
    for (std::size_t r = 0; r < m.region_count; ++r)
      if (!curve_is_valid(result_path(a.dir, r), job_key(m), r)) d.queue.push_back(static_cast<std::int64_t>(r));
    already_done = m.region_count - d.queue.size();
    d.total = d.queue.size();
    cli::note(a.quiet, a.dir + ": " + std::to_string(d.total) + " of " + std::to_string(m.region_count) +
                           " regions to simplify over " + std::to_string(size) + " ranks");
  } catch (const std::exception& e) {
    d.fatal_code = cli::exit_code_of(e);
    d.fatal = e.what();
  }

  std::thread local([&] {
    for (std::int64_t r; (r = d.next()) >= 0;) d.record(0, simplify_one(a.dir, r));
  });
  // Serve the other ranks until each has been told there is no more work.
  int active = size - 1;
  std::vector<char> buffer;
  while (active > 0) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    int count = 0;
    MPI_Get_count(&status, MPI_CHAR, &count);
    buffer.resize(static_cast<std::size_t>(count));
    MPI_Recv(buffer.data(), count, MPI_CHAR, status.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    d.record(status.MPI_SOURCE, RegionOutcome::from_json(nlohmann::json::parse(buffer.begin(), buffer.end())));
    std::int64_t r = d.next();
    MPI_Send(&r, 1, MPI_INT64_T, status.MPI_SOURCE, kTagAssign, MPI_COMM_WORLD);
    if (r < 0) --active;
  }
  local.join();
  give_back_thread_memory();
  const double region_seconds = seconds_since(start);

  nlohmann::json report = {{"command", "meshsimp-mpi"},
                           {"version", MESHSIMP_VERSION},
                           {"dir", a.dir},
                           {"ranks", size},
                           {"threads_per_rank", a.threads}};
  report["regions"] = stage_json(d, already_done, region_seconds, size);
  int code = cli::kOk;
  if (d.fatal_code != 0) {
    std::cerr << "meshsimp-mpi: error: " << d.fatal << '\n';
    code = d.fatal_code;
  } else if (!d.errors.empty()) {
    for (const std::string& e : d.errors) std::cerr << "meshsimp-mpi: error: " << e << '\n';
    std::cerr << "meshsimp-mpi: error: " << d.errors.size() << " regions failed; see `meshsimp job status " << a.dir
              << "`\n";
    code = cli::kInputError;
  }
  TaskServer tasks;
  tasks.dir = a.dir;
  tasks.size = size;
  tasks.quiet = a.quiet;
  if (code == cli::kOk) {
    cli::note(a.quiet, "region stage: " + std::to_string(region_seconds) + " s");
    if (!a.output.empty()) {
      try {
        auto note_fn = [&a](const std::string& s) { cli::note(a.quiet, s); };
        std::vector<TaskServer::PerRank> replays(static_cast<std::size_t>(size));
        const StitchStage s = job_stitch(
            a.dir, note_fn, [&](const std::vector<std::size_t>& regions, const std::vector<std::size_t>& collapses) {
              std::vector<Task> batch;
              for (std::size_t i = 0; i < regions.size(); ++i)
                batch.push_back({kStitchRegion, static_cast<double>(regions[i]), static_cast<double>(collapses[i]), 0});
              replays = tasks.run(batch, [](const Task& t) {
                return "stitch: region " + std::to_string(static_cast<std::size_t>(t.a));
              });
            });
        nlohmann::json replays_per_rank = nlohmann::json::array();
        for (int r = 0; r < size; ++r)
          replays_per_rank.push_back({{"rank", r}, {"regions", replays[r].tasks}, {"busy_seconds", replays[r].busy}});
        report["stitch"] = {{"reused", s.reused},
                            {"vertices", s.vertices},
                            {"faces", s.faces},
                            {"seam_vertices", s.seam_vertices},
                            {"per_rank", replays_per_rank},
                            {"seconds", s.seconds}};
        cli::Progress bar("seam pass", a.quiet);
        std::vector<std::size_t> cells_per_rank(static_cast<std::size_t>(size), 0);
        std::vector<double> cells_busy(static_cast<std::size_t>(size), 0);
        const FinishStage f = job_finish(
            a.dir, a.output, [&bar](double x) { bar.update(x); }, note_fn, -1, -1,
            [&](std::size_t round, std::size_t n, double keep) {
              std::vector<Task> batch;
              for (std::size_t c = 0; c < n; ++c)
                batch.push_back({kSeamCellCurve, static_cast<double>(round), static_cast<double>(c), keep});
              const std::vector<TaskServer::PerRank> done = tasks.run(batch, [round](const Task& t) {
                return "seam round " + std::to_string(round + 1) + ": cell " +
                       std::to_string(static_cast<std::size_t>(t.b));
              });
              for (std::size_t r = 0; r < done.size(); ++r)
                cells_per_rank[r] += done[r].tasks, cells_busy[r] += done[r].busy;
            });
        bar.finish();
        report["finish"] = {{"vertices", f.vertices},
                            {"faces", f.faces},
                            {"collapses", f.seam.collapses},
                            {"stop_reason", stop_reason_name(f.seam.stop)},
                            {"seam_rounds", f.rounds.size()},
                            {"seam_cells_per_rank", cells_per_rank},
                            {"seam_cells_busy_seconds", cells_busy},
                            {"seconds", f.seconds}};
        cli::note(a.quiet, "wrote " + a.output + ": " + std::to_string(f.vertices) + " vertices, " +
                               std::to_string(f.faces) + " faces");
      } catch (const std::exception& e) {
        std::cerr << "meshsimp-mpi: error: " << e.what() << '\n';
        code = cli::exit_code_of(e);
      }
    }
  }
  if (!a.output.empty()) tasks.stop();  // the workers wait for tasks until told there are none
  report["seconds"] = seconds_since(start);
  report["exit_code"] = code;
  if (!a.report.empty() && code != cli::kOutputError) {
    try {
      cli::write_json(a.report, report);
    } catch (const std::exception& e) {
      std::cerr << "meshsimp-mpi: error: " << e.what() << '\n';
      code = cli::kOutputError;
    }
  }
  return code;
}

int run_worker(const Args& a) {
  RegionOutcome last;  // region -1: the first request carries no result
  int code = cli::kOk;
  for (;;) {
    const std::string message = last.to_json().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, kTagRequest, MPI_COMM_WORLD);
    std::int64_t r = -1;
    MPI_Request request;
    MPI_Irecv(&r, 1, MPI_INT64_T, 0, kTagAssign, MPI_COMM_WORLD, &request);
    wait_quietly(&request);
    if (r < 0) break;
    last = simplify_one(a.dir, r);
    if (last.fatal_code != 0) code = last.fatal_code;  // rank 0 stops handing out work
  }
  if (!a.output.empty()) {
    const int tasks = run_worker_tasks(a);
    if (code == cli::kOk) code = tasks;
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  meshsimp::cli::keep_freed_memory();
  meshsimp::route_openmesh_log();  // before any thread: OpenMesh's log never reaches the console
  int provided = 0;
  // Only the main thread calls MPI; rank 0's worker thread does not.
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);

  Args a;
  CLI::App app{
      "meshsimp-mpi " MESHSIMP_VERSION
      ": simplify the regions of a partitioned job directory DIR over MPI ranks (mpirun -np N); "
      "with OUT, rank 0 then stitches and runs the seam pass. Same bytes as `meshsimp simplify --job`.\n"
      "Exit codes: 0 ok, 1 internal error, 2 usage error, 3 bad input (or regions failed), 4 output not written."};
  app.set_version_flag("--version", "meshsimp-mpi " MESHSIMP_VERSION);
  app.add_option("dir", a.dir, "Job directory made by `meshsimp job partition`, on a filesystem all ranks share")
      ->required();
  app.add_option("output", a.output, "Output mesh (format by extension); without it only the region stage runs");
  app.add_option("--threads", a.threads, "TBB threads per rank (default: all cores of the node)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--report", a.report, "Write a JSON report (per-rank regions and busy time) from rank 0");
  app.add_flag("--overwrite", a.overwrite, "Replace OUT and the report if they exist");
  app.add_flag("-q,--quiet", a.quiet, "No progress on stderr");
  int code = cli::kOk;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::ostringstream sink;  // only rank 0 prints help and usage errors
    code = rank == 0 ? app.exit(e) : app.exit(e, sink, sink);
    code = code == 0 ? cli::kOk : cli::kUsageError;
    MPI_Finalize();
    return code;
  }
  std::unique_ptr<tbb::global_control> threads;
  if (a.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, a.threads);
  try {
    code = rank == 0 ? run_rank0(a, size) : run_worker(a);
  } catch (const std::exception& e) {
    std::cerr << "meshsimp-mpi: internal error on rank " << rank << ": " << e.what() << '\n';
    MPI_Abort(MPI_COMM_WORLD, cli::kInternalError);
  }
  // Workers wait here while rank 0 stitches; a quiet wait leaves the cores to it.
  MPI_Request barrier;
  MPI_Ibarrier(MPI_COMM_WORLD, &barrier);
  wait_quietly(&barrier);
  MPI_Finalize();
  return code;
}
