#include "sqgrasp/common/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <stdexcept>
#include <string>

namespace sqgrasp {

void ParallelFor(std::size_t count, int num_threads, std::size_t grain,
                 const std::function<void(std::size_t, std::size_t)>& body) {
  if (num_threads < 0) {
    throw std::invalid_argument("ParallelFor(): num_threads is " + std::to_string(num_threads) +
                                "; pass 0 (all cores) or a positive count.");
  }
  if (grain == 0) throw std::invalid_argument("ParallelFor(): grain is 0; pass at least 1.");
  if (count == 0) return;
  if (count <= grain || num_threads == 1) {
    body(0, count);
    return;
  }
  tbb::task_arena arena(num_threads > 0 ? num_threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, count, grain),
        [&](const tbb::blocked_range<std::size_t>& range) { body(range.begin(), range.end()); });
  });
}

void ParallelForEach(std::size_t count, int num_threads,
                     const std::function<void(std::size_t)>& task) {
  ParallelFor(count, num_threads, 1, [&task](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) task(k);
  });
}

}  // namespace sqgrasp
