#pragma once

#include <cstddef>
#include <functional>

namespace sqgrasp {

/// Calls body(begin, end) on sub-ranges that together cover [0, count)
/// exactly once, on up to `num_threads` threads (0: all cores), each
/// sub-range about `grain` long (the last one may be shorter). With one
/// thread, or when count <= grain, it runs inline on the caller: starting the
/// worker threads costs milliseconds. Returns after every call has returned;
/// an exception thrown by a call is rethrown (the others may not have run).
/// Results are deterministic when each index writes only its own output.
/// @throws std::invalid_argument for num_threads < 0 or grain == 0.
void ParallelFor(std::size_t count, int num_threads, std::size_t grain,
                 const std::function<void(std::size_t begin, std::size_t end)>& body);

/// One task per index (grain 1): task(k) for k in [0, count), for work items
/// as large as a whole object's fit or grasp synthesis.
void ParallelForEach(std::size_t count, int num_threads,
                     const std::function<void(std::size_t k)>& task);

}  // namespace sqgrasp
