#pragma once

// Not installed: how the grasp and pipeline modules run one task per object.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cstddef>

namespace sqgrasp::internal {

/// Calls task(k) for k in [0, count) on `num_threads` threads (0: all
/// cores), one object per task. Below two objects, or with one thread, it
/// runs inline: starting TBB's workers costs milliseconds.
template <typename Task>
void ForEachObject(std::size_t count, int num_threads, const Task& task) {
  if (count < 2 || num_threads == 1) {
    for (std::size_t k = 0; k < count; ++k) task(k);
    return;
  }
  tbb::task_arena arena(num_threads > 0 ? num_threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 1),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t k = range.begin(); k != range.end(); ++k) task(k);
                      });
  });
}

}  // namespace sqgrasp::internal
