#pragma once
/// \file parallel_for.hpp
/// The one thread pool of sfd: the design's starts and the Monte Carlo's runs
/// both go through it. Tasks are independent and results go to the caller's
/// slots, so a result never depends on the number of threads.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace sfd {

/// 0 means all cores; never less than one thread.
inline unsigned thread_count(unsigned requested) {
  return std::max(1u, requested ? requested : std::thread::hardware_concurrency());
}

/// Runs task(0) … task(tasks − 1) on up to `threads` threads (0: all cores).
/// Without `poll` the calling thread works too; with it, the calling thread
/// only calls poll() about every 10 ms until the tasks end (progress, signals),
/// so that poll never races the workers for a core's attention. The first
/// exception from a task stops new tasks from starting and is rethrown once
/// every thread has joined; one from poll is rethrown the same way.
template <typename Task>
void parallel_for(std::size_t tasks, unsigned threads, const Task& task, const std::function<void()>& poll = {}) {
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> running{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto fail = [&] {
    std::lock_guard<std::mutex> lock(error_mutex);
    if (!error) error = std::current_exception();
    next = tasks;  // no new task starts
  };
  auto worker = [&] {
    for (std::size_t t; (t = next++) < tasks;) {
      try {
        task(t);
      } catch (...) {
        fail();
      }
    }
    --running;
  };
  const unsigned workers = unsigned(std::min<std::size_t>(thread_count(threads), std::max<std::size_t>(tasks, 1)));
  const unsigned spawned = poll ? workers : workers - 1;
  running = spawned + (poll ? 0 : 1);
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < spawned; ++i) pool.emplace_back(worker);
  if (poll) {
    try {
      while (running > 0) {
        poll();
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    } catch (...) {
      fail();
    }
  } else {
    worker();
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace sfd
