#pragma once
// Runs samples of a study on the threads of one process.
#include <filesystem>
#include <functional>
#include <vector>

#include "gerosim/stackup/sample.hpp"
#include "gerosim/stackup/study.hpp"

namespace gerosim::stackup {

struct RunOptions {
  int threads = 0;                      ///< 0: all hardware threads
  std::filesystem::path tables_folder;  ///< with Study::write_tables: sample_<index>.gtb goes here
};

/// Evaluates the samples `indices` (Sampler order), each on one thread, and hands every
/// outcome to `finished` as soon as it is done; `finished` is called under a lock, one at a
/// time, in completion order (which varies: outcomes themselves never depend on it). An
/// exception from `finished` stops the run and is rethrown.
void run_samples(const Study& study, const std::vector<int>& indices, const RunOptions& options,
                 const std::function<void(const SampleOutcome&)>& finished);

}  // namespace gerosim::stackup
