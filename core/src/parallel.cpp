#include "gerosim/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace gerosim {

namespace {

// The first exception of any item or of the progress callback; the others stop taking items.
class FirstError {
public:
  void capture() {
    const std::lock_guard lock(mutex_);
    if (!error_) error_ = std::current_exception();
    failed_ = true;
  }
  bool failed() const { return failed_; }
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

private:
  std::mutex mutex_;
  std::exception_ptr error_;
  std::atomic<bool> failed_{false};
};

}  // namespace

void parallel_for(int count, int threads, const std::function<void(int)>& body,
                  const std::function<void(int, int)>& progress) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, std::max(count, 1));
  std::atomic<int> next{0}, done{0};
  FirstError error;
  // The calling thread works too and, between its items, reports progress.
  int reported = -1;  // touched by the calling thread only
  auto worker = [&](bool reporter) {
    for (int i; !error.failed() && (i = next++) < count;) {
      try {
        body(i);
        const int now = ++done;
        if (reporter && progress && now * 100 / count != reported) {
          reported = now * 100 / count;
          progress(std::min(now, count), count);
        }
      } catch (...) {
        error.capture();  // a callback that raises (Ctrl-C in Python) stops the work like an item
      }
    }
  };
  // Every started thread is joined before anything leaves this function: a thread that cannot
  // be created (too many asked for) leaves the work to those that were.
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) {
    try {
      pool.emplace_back(worker, false);
    } catch (const std::system_error&) {
      break;
    }
  }
  worker(true);
  for (auto& t : pool) t.join();
  error.rethrow();
  if (progress && reported != 100) progress(count, count);
}

}  // namespace gerosim
