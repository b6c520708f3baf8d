// SPDX-License-Identifier: Apache-2.0
// Writing a file so that the path holds either the old content or the complete
// new one, never a half-written file: write a temporary sibling, flush it to
// disk, rename it over the target.
#pragma once

#include <functional>
#include <string>

namespace meshsimp {

// The temporary sibling is PATH.tmp-PID-N (unique per writer); a symbolic
// link at `path` is written through (its target is replaced, the link stays).
// `write` receives the temporary path and fills it. On any exception the
// temporary file is removed and the exception (or an OutputError naming `path`
// for failures of the flush or rename) propagates.
void write_file_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

}  // namespace meshsimp
