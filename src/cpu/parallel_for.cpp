// A small fork-join pool for the CPU backend (see parallel_for.hpp for why not OpenMP).
#include "trafficloc/cpu/parallel_for.hpp"

#include "trafficloc/core/error.hpp"

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define TL_CPU_RELAX() _mm_pause()
#else
#define TL_CPU_RELAX() std::this_thread::yield()
#endif

namespace trafficloc::cpu {

namespace {

// More chunks than threads, so a thread that runs takes over the share of one that does not.
constexpr int64_t kChunksPerThread = 8;
// How long an idle worker polls for the next job before it sleeps: back-to-back small ops on a
// quiet machine then start without a futex wake-up, and on a busy one a sleeping worker costs
// nothing.
constexpr int kIdleSpins = 4000;

thread_local bool inside_parallel_region = false;

struct Job {
  const std::function<void(int64_t, int64_t)>* body = nullptr;
  int64_t n = 0, chunk = 0, chunks = 0;
  int helpers_wanted = 0;
  std::atomic<int64_t> next{0};
  std::atomic<int64_t> finished{0};
  std::atomic<int> helpers_joined{0};
  std::mutex error_mutex;
  std::exception_ptr error;

  // Claims and runs chunks until none is left. The body is touched only for a claimed chunk,
  // and the caller waits for every claimed chunk, so a late helper never sees a dead body.
  void run_chunks() {
    for (;;) {
      const int64_t c = next.fetch_add(1, std::memory_order_relaxed);
      if (c >= chunks) return;
      try {
        (*body)(c * chunk, std::min(n, (c + 1) * chunk));
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
      finished.fetch_add(1, std::memory_order_release);
    }
  }
};

class Pool {
 public:
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
  }

  // Runs the job with up to `helpers` pool threads beside the caller; false when the pool is
  // busy with another caller's job (the caller then runs it alone).
  bool run(Job& job, const std::shared_ptr<Job>& shared, int helpers) {
    std::unique_lock<std::mutex> submit(submit_mutex_, std::try_to_lock);
    if (!submit.owns_lock()) return false;
    grow(helpers);
    job.helpers_wanted = helpers;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      current_ = shared;
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    inside_parallel_region = true;
    job.run_chunks();
    inside_parallel_region = false;
    // Wait only for chunks that were started; a helper that never woke up is not waited for.
    for (int spin = 0; job.finished.load(std::memory_order_acquire) < job.chunks; ++spin) {
      if (spin < kIdleSpins)
        TL_CPU_RELAX();
      else
        std::this_thread::yield();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    current_.reset();
    return true;
  }

 private:
  void grow(int helpers) {
    while (int(workers_.size()) < helpers) workers_.emplace_back([this] { work(); });
  }

  void work() {
    uint64_t seen = 0;
    for (;;) {
      for (int spin = 0; spin < kIdleSpins && generation_.load(std::memory_order_acquire) == seen; ++spin)
        TL_CPU_RELAX();
      std::shared_ptr<Job> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_.load(std::memory_order_relaxed) != seen; });
        if (stop_) return;
        seen = generation_.load(std::memory_order_relaxed);
        job = current_;
      }
      if (!job || job->helpers_joined.fetch_add(1) >= job->helpers_wanted) continue;
      inside_parallel_region = true;
      job->run_chunks();
      inside_parallel_region = false;
    }
  }

  std::mutex submit_mutex_;  // one job at a time
  std::mutex mutex_;         // guards current_ and stop_; generation_ changes under it
  std::condition_variable wake_;
  std::atomic<uint64_t> generation_{0};
  std::shared_ptr<Job> current_;
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

Pool& pool() {
  static Pool p;
  return p;
}

}  // namespace

void parallel_for(int threads, int64_t n, int64_t grain, const std::function<void(int64_t, int64_t)>& body) {
  if (n <= 0) return;
  grain = std::max<int64_t>(1, grain);
  const int64_t max_chunks = std::min<int64_t>(n / grain, int64_t(std::max(1, threads)) * kChunksPerThread);
  if (threads <= 1 || max_chunks <= 1 || inside_parallel_region) {
    body(0, n);
    return;
  }
  auto shared = std::make_shared<Job>();
  Job& job = *shared;
  job.body = &body;
  job.n = n;
  job.chunk = (n + max_chunks - 1) / max_chunks;
  job.chunks = (n + job.chunk - 1) / job.chunk;
  const int helpers = int(std::min<int64_t>(threads - 1, job.chunks - 1));
  if (!pool().run(job, shared, helpers)) {
    body(0, n);
    return;
  }
  if (job.error) std::rethrow_exception(job.error);
}

int default_cpu_threads() {
  if (const char* env = std::getenv("TRAFFICLOC_THREADS")) {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    TL_CHECK(end != env && *end == '\0' && v > 0 && v <= 256,
             "TRAFFICLOC_THREADS=" << env << ": expected a whole number of threads from 1 to 256");
    return int(v);
  }
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace trafficloc::cpu
