// A small persistent thread pool for the solver's data-parallel loops.
//
// run(n, fn) calls fn(task) for task = 0..n-1 across the threads and returns when all are
// done. Determinism does not depend on which thread runs which task: the solver's tasks
// write disjoint data and every reduction is summed over tasks in task order afterwards.
// No allocation per call (the callable is passed by reference), so the solver's inner
// loop stays allocation-free.
#pragma once

#include <algorithm>
#include <atomic>
#include <type_traits>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace aeroblocks::cfd {

class ThreadPool {
 public:
  // threads <= 0: std::thread::hardware_concurrency().
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  template <class Fn>
  void run(int tasks, Fn&& fn) {
    if (tasks <= 0) return;
    if (workers_.empty() || tasks == 1) {
      for (int t = 0; t < tasks; ++t) fn(t);
      return;
    }
    using F = std::remove_reference_t<Fn>;
    dispatch(tasks, [](void* ctx, int t) { (*static_cast<F*>(ctx))(t); }, const_cast<void*>(static_cast<const void*>(&fn)));
  }

 private:
  using TaskFn = void (*)(void*, int);
  void dispatch(int tasks, TaskFn fn, void* ctx);
  void worker_loop();
  void work();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  unsigned long generation_ = 0;
  int busy_ = 0;
  bool stop_ = false;
  TaskFn fn_ = nullptr;
  void* ctx_ = nullptr;
  int tasks_ = 0;
  std::atomic<int> next_task_{0};
};

}  // namespace aeroblocks::cfd
