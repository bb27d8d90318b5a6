// The project's parallel loops, so that no library writes its own
// std::thread loop:
//  - ParallelFor(n, threads, job): job(i) for every i in [0, n), each thread
//    taking the next index as it finishes one (pairs, images and blocks vary
//    in cost);
//  - ParallelForSlices(n, threads, job): job(begin, end) on `threads`
//    contiguous slices of [0, n), for loops whose items cost the same and
//    whose slice boundaries must not depend on timing;
//  - ThreadsFor(requested, jobs): the thread count a loop actually uses.
// Both loops run on the calling thread too, and rethrow the first exception
// a job threw once every thread has stopped. They start their threads per
// call: for a loop run many times a second (the native bundle adjuster's
// ~10 loops per iteration) ba/native/thread_pool keeps workers alive
// instead.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace vantage {

// `requested` threads, or every core when it is 0 or less; never more than
// `jobs` (a thread without a job only costs its start) and at least one.
inline int ThreadsFor(int requested, size_t jobs) {
  const int cores =
      static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const size_t threads = static_cast<size_t>(requested > 0 ? requested : cores);
  return static_cast<int>(std::max<size_t>(1, std::min(threads, jobs)));
}

template <typename Job>
void ParallelFor(size_t n, int num_threads, const Job& job) {
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (size_t i = next++; i < n && !failed; i = next++) {
      try {
        job(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  const size_t extra =
      std::min<size_t>(n, static_cast<size_t>(std::max(1, num_threads))) - 1;
  std::vector<std::thread> threads;
  for (size_t t = 0; t < extra && n > 0; ++t) threads.emplace_back(work);
  work();
  for (std::thread& thread : threads) thread.join();
  if (error) std::rethrow_exception(error);
}

// Slice t of `parts` is [n t / parts, n (t + 1) / parts): the same
// boundaries for the same n and thread count, whichever thread runs it.
template <typename Job>
void ParallelForSlices(size_t n, int num_threads, const Job& job) {
  const size_t parts = std::max<size_t>(
      1, std::min<size_t>(static_cast<size_t>(std::max(1, num_threads)), n));
  ParallelFor(parts, static_cast<int>(parts),
              [&](size_t t) { job(n * t / parts, n * (t + 1) / parts); });
}

}  // namespace vantage
