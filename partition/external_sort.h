// SPDX-License-Identifier: Apache-2.0
// Sorting more fixed-size records than memory holds: records are gathered
// up to a memory budget, each full batch is sorted and written as a run file,
// and the runs are merged on the way out. With one batch nothing touches the
// disk. Records must be trivially copyable with a strict weak order (<).
#pragma once

#include <algorithm>
#include <cstdio>
#include <memory>
#include <queue>
#include <string>
#include <vector>

#include "partition/scratch_files.h"

namespace meshsimp::scratch {

template <class Record>
class ExternalSort {
 public:
  // Run files are named PREFIX.N (removed by the destructor).
  ExternalSort(std::string prefix, std::size_t memory_bytes)
      : prefix_(std::move(prefix)), capacity_(std::max<std::size_t>(1024, memory_bytes / sizeof(Record))) {}
  ~ExternalSort() {
    for (std::size_t r = 0; r < runs_; ++r) std::remove(run_path(r).c_str());
  }
  ExternalSort(const ExternalSort&) = delete;

  void add(const Record& r) {
    if (batch_.size() == capacity_) spill();
    if (batch_.capacity() == 0) batch_.reserve(capacity_);
    batch_.push_back(r);
  }
  std::size_t runs() const { return runs_; }

  // Calls visit(record) for every record added, in ascending order (equal
  // records in no particular order). Once only.
  template <class Visit>
  void for_each_sorted(Visit&& visit) {
    if (runs_ == 0) {
      std::sort(batch_.begin(), batch_.end());
      for (const Record& r : batch_) visit(r);
      batch_ = {};
      return;
    }
    if (!batch_.empty()) spill();
    batch_ = {};
    struct Run {
      std::unique_ptr<Reader<Record>> reader;
      std::vector<Record> buffer;
      std::size_t at = 0, size = 0;
      bool refill() {
        size = reader->next(buffer);
        at = 0;
        return size > 0;
      }
    };
    std::vector<Run> runs(runs_);
    const std::size_t per_run = std::max<std::size_t>(256, capacity_ / (2 * runs_));
    auto later = [&runs](std::size_t a, std::size_t b) { return runs[b].buffer[runs[b].at] < runs[a].buffer[runs[a].at]; };
    std::priority_queue<std::size_t, std::vector<std::size_t>, decltype(later)> heads(later);
    for (std::size_t r = 0; r < runs_; ++r) {
      runs[r].reader = std::make_unique<Reader<Record>>(run_path(r));
      runs[r].buffer.resize(per_run);
      if (runs[r].refill()) heads.push(r);
    }
    while (!heads.empty()) {
      const std::size_t r = heads.top();
      heads.pop();
      Run& run = runs[r];
      visit(run.buffer[run.at]);
      if (++run.at < run.size || run.refill()) heads.push(r);
    }
  }

 private:
  std::string run_path(std::size_t r) const { return prefix_ + "." + std::to_string(r); }
  void spill() {
    std::sort(batch_.begin(), batch_.end());
    Writer out(run_path(runs_++));
    out.put(batch_.data(), batch_.size() * sizeof(Record));
    out.close();
    batch_.clear();
  }
  std::string prefix_;
  std::size_t capacity_;
  std::vector<Record> batch_;
  std::size_t runs_ = 0;
};

}  // namespace meshsimp::scratch
