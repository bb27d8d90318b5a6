// Internal to ba/native: a fixed set of worker threads that run one loop at
// a time (ParallelFor), started once per bundle adjustment so that the ~10
// parallel loops of every Levenberg-Marquardt iteration do not each start
// threads. Tasks are handed out in index order from a shared counter; each
// task writes only its own outputs, so results never depend on which thread
// ran a task, nor on how many threads there are.
//
// Why not the project's ParallelFor (pipeline/base/parallel_for.h): that one
// starts and joins its threads on every call, which is right for loops of
// long jobs (pairs, images, the Ceres backend's one evaluation pass per
// Ceres request), but a native iteration runs about ten loops, many of
// well under a millisecond (Ladybug-49: about 10 ms per iteration in all),
// where starting and joining threads on each would be a real share of the
// work. This pool keeps its threads for the whole solve.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace vantage::internal {

class ThreadPool {
 public:
  explicit ThreadPool(int num_threads);  // the caller counts as one
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs task(i) for i in [0, num_tasks) on every thread; returns when all
  // have finished.
  void ParallelFor(int64_t num_tasks, const std::function<void(int64_t)>& task);

 private:
  void WorkerLoop();
  void RunTasks();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int64_t)>* task_ = nullptr;
  int64_t num_tasks_ = 0;
  int64_t next_task_ = 0;  // guarded by mutex_
  uint64_t generation_ = 0;
  int busy_ = 0;
  bool stop_ = false;
};

}  // namespace vantage::internal
