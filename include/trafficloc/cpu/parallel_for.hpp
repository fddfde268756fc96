#pragma once
// The CPU backend's one way to run a loop on several threads.
//
// Why not OpenMP: an OpenMP parallel region ends with a barrier that waits for every thread of
// the team to arrive, so when another process holds one core, each region waits for a thread
// the scheduler has not run yet, and a forward pass of a few hundred small regions slows down
// 10-30x. Here the loop is cut into more chunks than threads; the calling thread takes chunks
// too and waits only for chunks that another thread has actually started, never for a thread
// to wake up. A worker that wakes late finds nothing left and goes back to sleep.
#include <algorithm>
#include <cstdint>
#include <functional>

namespace trafficloc::cpu {

// Calls body(begin, end) on disjoint ranges that cover [0, n), each at least `grain` items long
// (except the last), on up to `threads` threads including the caller. Runs serially when
// threads <= 1, when n < 2 * grain, and when called from inside another parallel_for (no nested
// parallelism). The first exception a body throws is rethrown in the caller after the others
// have finished.
void parallel_for(int threads, int64_t n, int64_t grain, const std::function<void(int64_t, int64_t)>& body);

// Convenience: body(i) for each i in [0, n).
template <class F>
void parallel_for_each(int threads, int64_t n, int64_t grain, F&& body) {
  parallel_for(threads, n, grain, [&body](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) body(i);
  });
}

// The grain (items per chunk) that gives each chunk about `work_per_chunk` units of work when
// one item costs `work_per_item`: loops below that total stay on one thread.
inline int64_t grain_for(int64_t work_per_chunk, int64_t work_per_item) {
  return work_per_item > 0 ? std::max<int64_t>(1, work_per_chunk / work_per_item) : work_per_chunk;
}

// Threads used when a CPU backend is made with threads = 0: TRAFFICLOC_THREADS if set to a
// positive integer, otherwise the hardware threads.
int default_cpu_threads();

}  // namespace trafficloc::cpu
