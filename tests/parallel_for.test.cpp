#include "sfd/parallel_for.hpp"

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

TEST_CASE("parallel for: every task runs once, whatever the number of threads", "[parallel_for]") {
  for (unsigned threads : {0u, 1u, 2u, 3u, 8u})
    for (std::size_t tasks : {std::size_t(0), std::size_t(1), std::size_t(7), std::size_t(100)}) {
      CAPTURE(threads, tasks);
      std::vector<std::atomic<int>> runs(tasks);
      sfd::parallel_for(tasks, threads, [&](std::size_t t) { ++runs[t]; });
      for (const auto& r : runs) CHECK(r == 1);
    }
  CHECK(sfd::thread_count(0) >= 1);
  CHECK(sfd::thread_count(5) == 5);
}

TEST_CASE("parallel for: the first exception stops new tasks and reaches the caller after every thread joined",
          "[parallel_for]") {
  std::atomic<int> started{0}, running{0}, most{0};
  auto task = [&](std::size_t t) {
    ++started;
    const int now = ++running;
    for (int m = most; now > m && !most.compare_exchange_weak(m, now);) {}
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    --running;
    if (t == 3) throw std::runtime_error("task 3");
  };
  CHECK_THROWS_WITH(sfd::parallel_for(1000, 2, task), "task 3");
  CHECK(running == 0);         // no task still running once the error arrives
  CHECK(started < 1000);       // the rest never started
  CHECK(most <= 2);            // never more threads than asked
}

TEST_CASE("parallel for: with a poll, the calling thread polls while the workers run every task", "[parallel_for]") {
  const auto caller = std::this_thread::get_id();
  std::atomic<int> on_caller{0}, done{0};
  int polls = 0;
  sfd::parallel_for(
      20, 2,
      [&](std::size_t) {
        if (std::this_thread::get_id() == caller) ++on_caller;
        std::this_thread::sleep_for(std::chrono::milliseconds(3));
        ++done;
      },
      [&] {
        CHECK(std::this_thread::get_id() == caller);
        ++polls;
      });
  CHECK(done == 20);
  CHECK(on_caller == 0);
  CHECK(polls >= 1);
  // A poll that throws stops the tasks not yet started; its error reaches the caller.
  std::atomic<int> ran{0};
  CHECK_THROWS_WITH(sfd::parallel_for(
                        1000, 1, [&](std::size_t) { ++ran, std::this_thread::sleep_for(std::chrono::milliseconds(1)); },
                        [] { throw std::runtime_error("stop"); }),
                    "stop");
  CHECK(ran < 1000);
}
