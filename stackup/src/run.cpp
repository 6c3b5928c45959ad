#include "gerosim/stackup/run.hpp"

#include <fmt/format.h>

#include <mutex>

#include "gerosim/core/parallel.hpp"

namespace gerosim::stackup {

void run_samples(const Study& study, const std::vector<int>& indices, const RunOptions& options,
                 const std::function<void(const SampleOutcome&)>& finished) {
  const Sampler sampler(study);
  const auto film_orders = nominal_film_orders(study);
  std::mutex mutex;
  parallel_for(static_cast<int>(indices.size()), options.threads, [&](int k) {
    const int index = indices[static_cast<std::size_t>(k)];
    const std::string table = study.write_tables && !options.tables_folder.empty()
                                  ? (options.tables_folder / fmt::format("sample_{:06d}.gtb", index)).string()
                                  : std::string();
    const SampleOutcome outcome = evaluate_sample(study, index, sampler.values(index), table, 1, film_orders);
    std::lock_guard lock(mutex);
    finished(outcome);
  });
}

}  // namespace gerosim::stackup
