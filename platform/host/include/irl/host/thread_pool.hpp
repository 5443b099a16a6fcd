#pragma once
/// \file
/// A small fixed pool of worker threads: the observer in the patrol task has two cores, so the
/// default is two workers. Tasks are run in submission order by whichever worker is free.

#include <condition_variable>
#include <cstdint>
#include <cstddef>
#include <functional>
#include <mutex>
#include <queue>
#include <thread>
#include <vector>

#include "irl/multi/mirl_star.hpp"

namespace irl::host {

class ThreadPool {
 public:
  /// Starts `workers` threads (at least one).
  explicit ThreadPool(std::size_t workers = 2);
  /// Finishes every queued task, then joins the workers.
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// Queues a task. Tasks must not throw; an exception escaping a task terminates the program.
  void Submit(std::function<void()> task);
  /// Blocks until every task submitted so far has finished.
  void Wait();
  /// Runs body(i) for i in [0, count) across the workers and waits for all of them.
  void ParallelFor(std::size_t count, const std::function<void(std::size_t)>& body);

  [[nodiscard]] std::size_t size() const { return workers_.size(); }

  /// An executor for the core's parallel work (irl::ParallelExecutor) that runs on this pool.
  [[nodiscard]] ParallelExecutor executor() {
    return ParallelExecutor{this, [](void* pool, std::int32_t count, void* task, void (*body)(void*, std::int32_t)) {
                              static_cast<ThreadPool*>(pool)->ParallelFor(
                                  static_cast<std::size_t>(count),
                                  [&](std::size_t i) { body(task, static_cast<std::int32_t>(i)); });
                            }};
  }

 private:
  void Run();

  std::vector<std::thread> workers_;
  std::queue<std::function<void()>> tasks_;
  std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable all_done_;
  std::size_t running_ = 0;
  bool stopping_ = false;
};

}  // namespace irl::host
