#pragma once
// Runs independent work items on all cores (angles of a table build, operating points of a
// sweep). The calling thread works too and reports progress between its items.
#include <functional>

namespace gerosim {

/// Runs body(i) for i in [0, count) on `threads` workers (0: all hardware threads). The first
/// exception thrown by any item stops the others and is rethrown in the caller.
/// progress(done, total) is called from the calling thread, about once per percent.
void parallel_for(int count, int threads, const std::function<void(int)>& body,
                  const std::function<void(int, int)>& progress = {});

}  // namespace gerosim
