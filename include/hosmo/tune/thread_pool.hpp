/// @file
/// A fixed-size thread pool with a blocking, index-ordered parallel_for:
/// every task writes its own slot, so results never depend on the thread
/// count or on scheduling.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hosmo {

class ThreadPool {
 public:
  /// `threads` ≤ 0 uses the hardware concurrency.  With one thread, tasks run
  /// on the caller's thread.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  [[nodiscard]] int size() const noexcept { return threads_; }

  /// Runs f(i) for i in [0, count) and waits for all.  If tasks throw, the
  /// exception of the lowest index is rethrown (deterministically).
  void parallel_for(long count, const std::function<void(long)>& f);

 private:
  void worker();
  void drain();
  int threads_ = 1;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(long)>* task_ = nullptr;
  long count_ = 0, next_ = 0, finished_ = 0;
  std::size_t generation_ = 0;
  bool stop_ = false;
  long error_index_ = -1;
  std::exception_ptr error_;
};

}  // namespace hosmo
