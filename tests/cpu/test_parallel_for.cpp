// parallel_for: every index exactly once, serial nesting, exceptions, concurrent callers, and
// the TRAFFICLOC_THREADS default.
#include "trafficloc/cpu/parallel_for.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <thread>
#include <vector>

namespace {

using trafficloc::cpu::default_cpu_threads;
using trafficloc::cpu::parallel_for;
using trafficloc::cpu::parallel_for_each;

TEST(ParallelFor, CoversEveryIndexExactlyOnce) {
  for (int threads : {1, 2, 3, 8})
    for (int64_t n : {0, 1, 7, 64, 1000, 100003})
      for (int64_t grain : {1, 5, 64, 1 << 20}) {
        std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
        std::atomic<int64_t> calls{0};
        parallel_for(threads, n, grain, [&](int64_t begin, int64_t end) {
          ASSERT_LT(begin, end);
          // Each range is at least `grain` long except the one that ends at n.
          if (end != n) {
            EXPECT_GE(end - begin, grain);
          }
          for (int64_t i = begin; i < end; ++i) hits[size_t(i)]++;
          calls++;
        });
        for (int64_t i = 0; i < n; ++i) ASSERT_EQ(hits[size_t(i)].load(), 1) << "n " << n << " i " << i;
        if (n > 0 && (threads == 1 || n <= grain)) {
          EXPECT_EQ(calls.load(), 1);  // serial: one call
        }
      }
}

TEST(ParallelFor, UsesMoreThanOneThreadOnBigLoops) {
  // Chunks sleep, so the caller cannot take them all before the worker wakes up.
  std::vector<std::thread::id> ids(64);
  parallel_for_each(2, 64, 1, [&](int64_t i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ids[size_t(i)] = std::this_thread::get_id();
  });
  bool other = false;
  for (const auto& id : ids) other |= id != std::this_thread::get_id();
  EXPECT_TRUE(other);
}

TEST(ParallelFor, NestedLoopsRunSeriallyAndCorrectly) {
  std::vector<std::atomic<int>> hits(100 * 50);
  parallel_for_each(4, 100, 1, [&](int64_t i) {
    const auto outer_thread = std::this_thread::get_id();
    parallel_for_each(4, 50, 1, [&](int64_t j) {
      EXPECT_EQ(std::this_thread::get_id(), outer_thread);  // no nested parallelism
      hits[size_t(i * 50 + j)]++;
    });
  });
  for (const auto& h : hits) ASSERT_EQ(h.load(), 1);
}

TEST(ParallelFor, RethrowsTheBodysExceptionAfterTheOthersFinish) {
  std::atomic<int> done{0};
  EXPECT_THROW(parallel_for(2, 1000, 10,
                            [&](int64_t begin, int64_t end) {
                              if (begin <= 500 && 500 < end) throw std::runtime_error("chunk 500");
                              done += int(end - begin);
                            }),
               std::runtime_error);
  EXPECT_GT(done.load(), 0);
  // The pool is usable afterwards.
  std::atomic<int64_t> sum{0};
  parallel_for_each(2, 1000, 10, [&](int64_t i) { sum += i; });
  EXPECT_EQ(sum.load(), 999 * 1000 / 2);
}

TEST(ParallelFor, ConcurrentCallersEachGetTheirWholeLoop) {
  std::vector<std::thread> callers;
  std::atomic<int> failures{0};
  for (int c = 0; c < 4; ++c)
    callers.emplace_back([&, c] {
      for (int round = 0; round < 50; ++round) {
        std::atomic<int64_t> sum{0};
        const int64_t n = 1000 + c;
        parallel_for_each(2, n, 16, [&](int64_t i) { sum += i; });
        if (sum.load() != n * (n - 1) / 2) failures++;
      }
    });
  for (auto& t : callers) t.join();
  EXPECT_EQ(failures.load(), 0);
}

TEST(ParallelFor, DefaultThreadsFollowTheEnvironment) {
  setenv("TRAFFICLOC_THREADS", "3", 1);
  EXPECT_EQ(default_cpu_threads(), 3);
  setenv("TRAFFICLOC_THREADS", "three", 1);
  EXPECT_THROW(default_cpu_threads(), std::exception);
  setenv("TRAFFICLOC_THREADS", "0", 1);
  EXPECT_THROW(default_cpu_threads(), std::exception);
  unsetenv("TRAFFICLOC_THREADS");
  EXPECT_GE(default_cpu_threads(), 1);
}

}  // namespace
