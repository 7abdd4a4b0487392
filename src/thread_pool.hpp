// One persistent pool of worker threads for every batch binding, sized by the
// `threads=` keyword, RANGEFUSE_NUM_THREADS, or the machine's cores. Plain C++
// (no Python), so the C++ tests exercise it too.
#pragma once

#include <cstddef>
#include <functional>

namespace rangefuse::engine {

// More threads than the hardware runs at once only cost memory and switches:
// threads= and RANGEFUSE_NUM_THREADS are capped at thread_cap(), that many
// times the hardware's thread count, and never above max_threads.
constexpr std::size_t oversubscription = 4;
constexpr std::size_t max_threads = 1024;
std::size_t thread_cap();

// What RANGEFUSE_NUM_THREADS says: unset, a count in [1, thread_cap()] (larger
// integers are capped), or not a positive decimal integer (ignored).
enum class ThreadEnv { unset, valid, capped, invalid };

struct ThreadSetting {
  std::size_t threads;  // the default thread count this gives
  ThreadEnv env;
  const char* text;  // the variable's value, or null when unset
};

// The default thread count: RANGEFUSE_NUM_THREADS when it is an integer >= 1
// (at most thread_cap()), otherwise std::thread::hardware_concurrency() (at least 1).
ThreadSetting thread_setting();
inline std::size_t default_threads() { return thread_setting().threads; }

// Runs task(0) ... task(count - 1) on at most `threads` threads, the caller's
// included, and returns when all are done. Call it with the GIL released; the
// tasks must not touch Python. The first exception a task throws (std::bad_alloc
// included) is rethrown here after every task has finished, so the binding
// turns it into a Python exception instead of std::terminate. A call made while the
// pool is busy with another caller's batch runs its tasks on the calling thread.
void parallel_for(std::size_t count, std::size_t threads, const std::function<void(std::size_t)>& task);

}  // namespace rangefuse::engine
