#pragma once
/// \file interruptible.hpp
/// Long native work (a design, a Monte Carlo) runs on a thread of its own with
/// the GIL released, while the calling thread wakes ten times a second to run
/// Python's signal handlers and the user's progress callback. So Ctrl-C and
/// callbacks work whatever threads the work itself uses, and other Python
/// threads run meanwhile.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include <nanobind/nanobind.h>

namespace sfd::python {

namespace nb = nanobind;

/// Runs work() and returns its value. `stop` is raised when Ctrl-C arrives or
/// tick() raises; the work should then end soon (keeping what it has). A
/// Python error from a tick, or KeyboardInterrupt, is re-raised after the
/// work has ended unless `keep_on_interrupt` and the error is KeyboardInterrupt
/// or a callback's StopIteration (then the work's value is returned: a design
/// keeps its best point).
template <typename R>
R run_interruptible(const std::function<R()>& work, std::atomic<bool>& stop, const std::function<void()>& tick,
                    bool keep_on_interrupt, bool* interrupted = nullptr) {
  std::mutex mutex;
  std::condition_variable finished;
  bool done = false;
  std::optional<R> value;
  std::exception_ptr failure;
  std::thread worker([&] {
    try {
      value.emplace(work());
    } catch (...) {
      failure = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex);
    done = true;
    finished.notify_all();
  });
  std::optional<nb::python_error> pending;
  std::exception_ptr tick_failure;  // anything else a tick threw: the worker must be joined first
  bool by_signal = false, asked_to_stop = false;  // Ctrl-C; a callback's StopIteration
  for (;;) {
    {
      nb::gil_scoped_release unlocked;
      std::unique_lock<std::mutex> lock(mutex);
      if (finished.wait_for(lock, std::chrono::milliseconds(100), [&] { return done; })) break;
    }
    if (pending || tick_failure) continue;  // stopping already: wait for the work to end
    try {
      if (PyErr_CheckSignals() != 0) {
        by_signal = PyErr_ExceptionMatches(PyExc_KeyboardInterrupt);
        throw nb::python_error();
      }
      if (tick) tick();
    } catch (nb::python_error& e) {
      asked_to_stop = e.matches(PyExc_StopIteration);
      pending.emplace(std::move(e));
      stop = true;
    } catch (...) {
      tick_failure = std::current_exception();
      stop = true;
    }
  }
  worker.join();
  if (tick_failure) std::rethrow_exception(tick_failure);
  if (interrupted) *interrupted = by_signal;
  if (pending && !((by_signal || asked_to_stop) && keep_on_interrupt && value)) throw std::move(*pending);
  if (failure) std::rethrow_exception(failure);
  if (tick && !pending) tick();  // the final state
  return std::move(*value);
}

/// The latest progress report of native work (put from any thread), taken by
/// the calling thread's tick when there is a new one.
template <typename Progress>
class LatestProgress {
 public:
  void put(const Progress& p) {
    std::lock_guard<std::mutex> lock(mutex_);
    latest_ = p;
    fresh_ = true;
  }
  bool take(Progress& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!fresh_) return false;
    out = latest_;
    fresh_ = false;
    return true;
  }

 private:
  std::mutex mutex_;
  Progress latest_{};
  bool fresh_ = false;
};

}  // namespace sfd::python
