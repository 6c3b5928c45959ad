#pragma once
// The ranks of an MPI launch (mpirun -n R gerosim-stackup ...), or a single process. Built
// without MPI, or started without mpirun, there is one rank and nothing here touches MPI.
#include <functional>
#include <string>
#include <vector>

#include "gerosim/stackup/run.hpp"
#include "gerosim/stackup/store.hpp"

namespace gerosim::apps {

class Cluster {
public:
  Cluster(int& argc, char**& argv);  ///< joins the MPI job if launched by an MPI starter
  ~Cluster();                        ///< MPI_Finalize
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Ends every rank at once after an error on one of them (MPI_Abort); no-op for one rank.
  void abort(int exit_code) const;

  /// Shares `remaining` (meaningful on rank 0, sent to the others) between the ranks, each running
  /// its share on `options.threads` threads. Rank 0 records every outcome in `store` (null on
  /// the other ranks) and calls `recorded` after each. Returns when all samples are recorded.
  void run(const stackup::Study& study, std::vector<int> remaining, const stackup::RunOptions& options,
           stackup::ResultStore* store, const std::function<void(const stackup::SampleOutcome&)>& recorded) const;

private:
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
};

}  // namespace gerosim::apps
