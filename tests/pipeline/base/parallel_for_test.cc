#include "pipeline/base/parallel_for.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "pipeline/base/stopwatch.h"

namespace vantage {
namespace {

TEST(ParallelFor, RunsEveryIndexExactlyOnce) {
  for (int threads : {1, 2, 7}) {
    std::vector<std::atomic<int>> runs(1000);
    ParallelFor(runs.size(), threads, [&](size_t i) { ++runs[i]; });
    for (size_t i = 0; i < runs.size(); ++i) {
      ASSERT_EQ(runs[i].load(), 1) << "index " << i << ", threads " << threads;
    }
  }
  ParallelFor(0, 4, [](size_t) { FAIL() << "no job for n = 0"; });
}

TEST(ParallelFor, UsesNoMoreThreadsThanAskedAndRunsOnTheCaller) {
  std::mutex mutex;
  std::set<std::thread::id> seen;
  ParallelFor(200, 2, [&](size_t) {
    std::lock_guard<std::mutex> lock(mutex);
    seen.insert(std::this_thread::get_id());
  });
  EXPECT_LE(seen.size(), 2u);
  std::set<std::thread::id> one;
  ParallelFor(50, 1, [&](size_t) { one.insert(std::this_thread::get_id()); });
  EXPECT_EQ(one, std::set<std::thread::id>{std::this_thread::get_id()});
}

TEST(ParallelFor, RethrowsAJobsExceptionAfterEveryThreadStopped) {
  std::atomic<int> running{0};
  EXPECT_THROW(ParallelFor(100, 2,
                           [&](size_t i) {
                             ++running;
                             if (i == 3) {
                               --running;
                               throw std::runtime_error("job 3");
                             }
                             --running;
                           }),
               std::runtime_error);
  EXPECT_EQ(running.load(), 0);  // nobody is still inside a job
}

TEST(ParallelForSlices, SlicesCoverTheRangeWithFixedBoundaries) {
  for (size_t n : {0u, 1u, 5u, 1001u}) {
    for (int threads : {1, 2, 3, 16}) {
      std::mutex mutex;
      std::vector<std::pair<size_t, size_t>> slices;
      ParallelForSlices(n, threads, [&](size_t begin, size_t end) {
        std::lock_guard<std::mutex> lock(mutex);
        slices.emplace_back(begin, end);
      });
      std::sort(slices.begin(), slices.end());
      // Contiguous, in order, covering [0, n), at most `threads` slices,
      // and each boundary n t / parts: the same for every run.
      const size_t parts = slices.size();
      ASSERT_GE(parts, 1u);
      EXPECT_LE(parts, static_cast<size_t>(threads));
      for (size_t t = 0; t < parts; ++t) {
        EXPECT_EQ(slices[t].first, n * t / parts);
        EXPECT_EQ(slices[t].second, n * (t + 1) / parts);
      }
      EXPECT_EQ(slices.back().second, n);
    }
  }
}

TEST(ThreadsFor, AllCoresWhenUnsetNeverMoreThanTheJobs) {
  const int cores =
      static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(ThreadsFor(0, 1000), cores);
  EXPECT_EQ(ThreadsFor(-1, 1000), cores);
  EXPECT_EQ(ThreadsFor(3, 1000), 3);
  EXPECT_EQ(ThreadsFor(8, 2), 2);
  EXPECT_EQ(ThreadsFor(8, 0), 1);
}

TEST(Stopwatch, CountsUpAndLapRestarts) {
  Stopwatch watch;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const double first = watch.Seconds();
  EXPECT_GE(first, 0.099);
  EXPECT_GE(watch.Seconds(), first);  // monotonic
  const double lap = watch.Lap();
  EXPECT_GE(lap, first);
  EXPECT_LT(watch.Seconds(), lap);  // restarted by Lap()
}

}  // namespace
}  // namespace vantage
