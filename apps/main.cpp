// SPDX-License-Identifier: Apache-2.0
// meshsimp: accurate mesh simplification (AMQE/SMQE edge collapse) and
// Metro-style measurement. One binary, one subcommand per task.
#include <exception>
#include <iostream>
#include <new>

#include "apps/cli.h"
#include "mesh/openmesh_log.h"

int main(int argc, char** argv) {
  using namespace meshsimp;
  cli::keep_freed_memory();
  route_openmesh_log();  // before any thread: OpenMesh's log never reaches the console
  CLI::App app{"meshsimp " MESHSIMP_VERSION
               ": accurate triangle-mesh simplification and two-sided distance measurement.\n"
               "Exit codes: 0 ok, 1 internal error, 2 usage error, 3 bad input file, 4 output not written,\n"
               "5 target not reached (simplify --strict)."};
  app.set_version_flag("--version", "meshsimp " MESHSIMP_VERSION);
  app.require_subcommand(1);
  const cli::Runner simplify = cli::register_simplify(app);
  const cli::Runner measure = cli::register_measure(app);
  const cli::Runner info = cli::register_info(app);
  const cli::Runner job = cli::register_job(app);
  const cli::Runner check = cli::register_check(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? cli::kOk : cli::kUsageError;
  }
  try {
    if (app.got_subcommand("simplify")) return simplify();
    if (app.got_subcommand("measure")) return measure();
    if (app.got_subcommand("info")) return info();
    if (app.got_subcommand("job")) return job();
    if (app.got_subcommand("check")) return check();
    return cli::kUsageError;
  } catch (const std::bad_alloc&) {
    std::cerr << "meshsimp: error: out of memory\n";
    return cli::kInternalError;
  } catch (const std::exception& e) {
    const int code = cli::exit_code_of(e);
    std::cerr << (code == cli::kInternalError ? "meshsimp: internal error: " : "meshsimp: error: ") << e.what() << '\n';
    return code;
  }
}
