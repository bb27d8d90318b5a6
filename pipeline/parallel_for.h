// Runs job(i) for i in [0, n) on up to `num_threads` threads, each taking
// the next index as it finishes one (pairs and images vary in cost). The
// first exception thrown by a job is rethrown after every thread stopped.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace vantage {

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

}  // namespace vantage
