#include "cluster.hpp"

#include <fmt/format.h>

#include <cstdlib>

#ifdef GEROSIM_WITH_MPI
#include <mpi.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#endif

#include "gerosim/core/error.hpp"

namespace gerosim::apps {

namespace {

// Open MPI, MPICH and PMIx starters set one of these; without them the app runs alone and
// never initialises MPI (a singleton MPI_Init can be slow or fail inside containers).
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

#ifndef GEROSIM_WITH_MPI

Cluster::Cluster(int&, char**&) {
  if (launched_by_mpi())
    throw InputError("gerosim-stackup was built without MPI (install libopenmpi-dev and reconfigure) but was started by mpirun");
}
Cluster::~Cluster() = default;
void Cluster::abort(int) const {}

void Cluster::run(const stackup::Study& study, std::vector<int> remaining, const stackup::RunOptions& options,
                  stackup::ResultStore* store, const std::function<void(const stackup::SampleOutcome&)>& recorded) const {
  stackup::run_samples(study, remaining, options, [&](const stackup::SampleOutcome& o) {
    store->record(o, "rank 0");
    recorded(o);
  });
}

#else

namespace {

using json = nlohmann::json;
constexpr int outcome_tag = 17;

json to_json(const stackup::SampleOutcome& o) {
  auto numbers = [](const std::vector<double>& v) {
    json a = json::array();
    for (double x : v) a.push_back(std::isfinite(x) ? json(x) : json(nullptr));
    return a;
  };
  return {{"index", o.index}, {"status", stackup::to_string(o.status)}, {"reason", o.reason},
          {"inputs", numbers(o.inputs)}, {"outputs", numbers(o.outputs)}, {"geometry_s", o.geometry_s},
          {"solve_s", o.solve_s}};
}

stackup::SampleOutcome from_json(const json& j) {
  auto numbers = [](const json& a) {
    std::vector<double> v;
    for (const json& x : a) v.push_back(x.is_null() ? std::nan("") : x.get<double>());
    return v;
  };
  stackup::SampleOutcome o;
  o.index = j.at("index").get<int>();
  o.status = stackup::sample_status_from_string(j.at("status").get<std::string>());
  o.reason = j.at("reason").get<std::string>();
  o.inputs = numbers(j.at("inputs"));
  o.outputs = numbers(j.at("outputs"));
  o.geometry_s = j.at("geometry_s").get<double>();
  o.solve_s = j.at("solve_s").get<double>();
  return o;
}

}  // namespace

Cluster::Cluster(int& argc, char**& argv) {
  if (!launched_by_mpi()) return;
  int provided = 0;
  // Worker threads send their own outcomes, one MPI call at a time under a mutex.
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  mpi_ = true;
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw InputError("this MPI library cannot be called from several threads (MPI_THREAD_SERIALIZED): run with -j 1 per rank is not enough, rebuild against Open MPI");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Cluster::~Cluster() {
  if (mpi_) MPI_Finalize();
}

void Cluster::abort(int exit_code) const {
  if (mpi_ && size_ > 1) MPI_Abort(MPI_COMM_WORLD, exit_code);
}

namespace {

// Rank 0 knows what is left (it owns the database) and tells the others; rank r takes every
// size-th sample: samples cost about the same, and the share is known to every rank without
// messages.
std::vector<int> share_of(int rank, int size, std::vector<int>& remaining) {
  int count = static_cast<int>(remaining.size());
  MPI_Bcast(&count, 1, MPI_INT, 0, MPI_COMM_WORLD);
  remaining.resize(static_cast<std::size_t>(count));
  if (count > 0) MPI_Bcast(remaining.data(), count, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> mine;
  for (int k = rank; k < count; k += size) mine.push_back(remaining[static_cast<std::size_t>(k)]);
  return mine;
}

// A rank other than 0: its samples, each outcome sent to rank 0 as JSON.
void run_worker_rank(const stackup::Study& study, const std::vector<int>& mine, const stackup::RunOptions& options, std::mutex& mpi) {
  stackup::run_samples(study, mine, options, [&](const stackup::SampleOutcome& o) {
    const std::string message = to_json(o).dump();
    std::lock_guard lock(mpi);
    MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, outcome_tag, MPI_COMM_WORLD);
  });
  std::lock_guard lock(mpi);
  MPI_Barrier(MPI_COMM_WORLD);
}

// Rank 0's receiver: the other ranks' `remote` outcomes, recorded as they come (until `stop`).
void receive_outcomes(int remote, const std::atomic<bool>& stop, std::mutex& mpi, std::mutex& record, stackup::ResultStore* store,
                      const std::function<void(const stackup::SampleOutcome&)>& recorded) {
  for (int received = 0; received < remote && !stop;) {
    int ready = 0;
    MPI_Status status;
    std::string message;
    {
      std::lock_guard lock(mpi);
      MPI_Iprobe(MPI_ANY_SOURCE, outcome_tag, MPI_COMM_WORLD, &ready, &status);
      if (ready) {
        int length = 0;
        MPI_Get_count(&status, MPI_CHAR, &length);
        message.resize(static_cast<std::size_t>(length));
        MPI_Recv(message.data(), length, MPI_CHAR, status.MPI_SOURCE, outcome_tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      }
    }
    if (!ready) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    const stackup::SampleOutcome o = from_json(json::parse(message));
    std::lock_guard lock(record);
    store->record(o, fmt::format("rank {}", status.MPI_SOURCE));
    recorded(o);
    ++received;
  }
}

}  // namespace

void Cluster::run(const stackup::Study& study, std::vector<int> remaining, const stackup::RunOptions& options,
                  stackup::ResultStore* store, const std::function<void(const stackup::SampleOutcome&)>& recorded) const {
  const std::string me = fmt::format("rank {}", rank_);
  if (!mpi_ || size_ == 1) {
    stackup::run_samples(study, remaining, options, [&](const stackup::SampleOutcome& o) {
      store->record(o, me);
      recorded(o);
    });
    return;
  }
  const std::vector<int> mine = share_of(rank_, size_, remaining);
  std::mutex mpi;  // MPI_THREAD_SERIALIZED: one MPI call at a time
  if (rank_ != 0) return run_worker_rank(study, mine, options, mpi);
  // Rank 0: a receiver thread records the other ranks' outcomes while this rank's threads work.
  const int remote = static_cast<int>(remaining.size()) - static_cast<int>(mine.size());
  std::mutex record;  // the store is thread-safe; this keeps `recorded` one at a time
  std::exception_ptr receiver_error;
  std::atomic<bool> stop{false};
  std::thread receiver([&] {
    try {
      receive_outcomes(remote, stop, mpi, record, store, recorded);
    } catch (...) {
      receiver_error = std::current_exception();
    }
  });
  try {
    stackup::run_samples(study, mine, options, [&](const stackup::SampleOutcome& o) {
      std::lock_guard lock(record);
      store->record(o, me);
      recorded(o);
    });
  } catch (...) {
    stop = true;
    receiver.join();
    throw;
  }
  receiver.join();
  if (receiver_error) std::rethrow_exception(receiver_error);
  std::lock_guard lock(mpi);
  MPI_Barrier(MPI_COMM_WORLD);
}

#endif

}  // namespace gerosim::apps
