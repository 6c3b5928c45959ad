#include "gerosim/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace gerosim {

void parallel_for(int count, int threads, const std::function<void(int)>& body,
                  const std::function<void(int, int)>& progress) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, std::max(count, 1));
  std::atomic<int> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  // The calling thread works too and, between its items, reports progress.
  int reported = -1;  // touched by the calling thread only
  auto worker = [&](bool reporter) {
    for (int i; !failed && (i = next++) < count;) {
      try {
        body(i);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
      const int now = ++done;
      if (reporter && progress && now * 100 / count != reported) {
        reported = now * 100 / count;
        progress(std::min(now, count), count);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, false);
  worker(true);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (progress && reported != 100) progress(count, count);
}

}  // namespace gerosim
