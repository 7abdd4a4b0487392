// The engine's persistent pool (src/thread_pool.cpp): every task runs
// once, a throwing task reaches the caller instead of std::terminate, and
// callers from several threads at once all finish.
#include <atomic>
#include <new>
#include <stdexcept>
#include <thread>
#include <vector>

#include "catch_compat.hpp"
#include "thread_pool.hpp"

using rangefuse::engine::parallel_for;

TEST_CASE("parallel_for runs every task exactly once on any thread count", "[thread_pool]") {
  for (std::size_t threads : {1u, 2u, 3u, 8u}) {
    for (std::size_t count : {0u, 1u, 2u, 7u, 100u}) {
      std::vector<std::atomic<int>> runs(count);
      parallel_for(count, threads, [&](std::size_t i) { runs[i].fetch_add(1); });
      for (std::size_t i = 0; i < count; ++i) CHECK(runs[i].load() == 1);
    }
  }
}

TEST_CASE("parallel_for rethrows a worker's exception after all tasks finish", "[thread_pool]") {
  std::atomic<int> finished{0};
  const auto task = [&](std::size_t i) {
    if (i == 3) throw std::bad_alloc();
    finished.fetch_add(1);
  };
  CHECK_THROWS_AS(parallel_for(16, 4, task), std::bad_alloc);
  CHECK(finished.load() == 15);
  // The pool still works afterwards.
  std::atomic<int> again{0};
  parallel_for(10, 4, [&](std::size_t) { again.fetch_add(1); });
  CHECK(again.load() == 10);
  CHECK_THROWS_AS(parallel_for(1, 1, [](std::size_t) { throw std::runtime_error("one task"); }), std::runtime_error);
}

TEST_CASE("parallel_for from several threads at once", "[thread_pool]") {
  std::atomic<long> total{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 4; ++c) {
    callers.emplace_back([&] {
      for (int round = 0; round < 50; ++round) parallel_for(20, 3, [&](std::size_t i) { total.fetch_add(long(i)); });
    });
  }
  for (std::thread& t : callers) t.join();
  CHECK(total.load() == 4L * 50L * 190L);
}
