#pragma once
// The results database of a study (SQLite): one row per finished sample, written in its own
// transaction as soon as the sample is done, so that a crash loses nothing and a resume knows
// exactly which samples are left. Schema: docs/study-file.md.
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <vector>

#include "gerosim/stackup/sample.hpp"

namespace gerosim::stackup {

class ResultStore {
public:
  enum class Mode { create, resume };
  /// create: makes a new database (refuses an existing one that holds samples);
  /// resume: opens an existing one and checks that it belongs to this study (same SHA-256).
  /// Throws InputError/IoError naming the file and what is wrong.
  ResultStore(const std::filesystem::path& path, const Study& study, Mode mode);
  ~ResultStore();
  ResultStore(const ResultStore&) = delete;
  ResultStore& operator=(const ResultStore&) = delete;

  std::set<int> finished() const;
  /// Records one sample in one transaction; thread-safe. A sample already recorded is an error.
  void record(const SampleOutcome& outcome, const std::string& worker);
  /// Every recorded sample, ordered by index.
  std::vector<SampleOutcome> outcomes() const;
  const std::filesystem::path& path() const { return path_; }

private:
  struct Db;
  std::unique_ptr<Db> db_;
  std::filesystem::path path_;
  mutable std::mutex mutex_;
};

}  // namespace gerosim::stackup
