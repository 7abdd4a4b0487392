#include "fork_safe_mutex.hpp"

#include <algorithm>
#include <chrono>
#include <new>
#include <thread>
#include <vector>

#if defined(__unix__) || defined(__APPLE__)
#include <pthread.h>
#define RANGEFUSE_HAVE_ATFORK 1
#endif

namespace rangefuse::bindings {

// The live mutexes, guarded by `guard` (itself held across fork by the handlers).
struct ForkRegistry {
  std::mutex guard;
  std::vector<ForkSafeMutex*> live;
};

ForkRegistry& fork_registry() {
  static ForkRegistry* registry = new ForkRegistry();  // never destroyed: statics may outlive it at exit
  return *registry;
}

struct ForkHandlers {
  // Takes every registered mutex, waiting at most fork_wait_seconds for each busy one.
  static void prepare() {
    ForkRegistry& r = fork_registry();
    r.guard.lock();
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(fork_wait_seconds);
    for (ForkSafeMutex* m : r.live) {
      m->held_for_fork_ = m->mutex_.try_lock();
      while (!m->held_for_fork_ && std::chrono::steady_clock::now() < give_up) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        m->held_for_fork_ = m->mutex_.try_lock();
      }
    }
  }

  static void parent() {
    ForkRegistry& r = fork_registry();
    for (ForkSafeMutex* m : r.live) release(*m);
    r.guard.unlock();
  }

  // The one thread of the child took each held mutex and frees it; one it
  // could not take belongs to a thread the child does not have: made anew.
  static void child() {
    ForkRegistry& r = fork_registry();
    for (ForkSafeMutex* m : r.live) {
      if (m->held_for_fork_) {
        release(*m);
      } else {
        new (&m->mutex_) std::mutex();
      }
    }
    r.guard.unlock();
  }

  static void release(ForkSafeMutex& m) {
    if (m.held_for_fork_) m.mutex_.unlock();
    m.held_for_fork_ = false;
  }

  static void install() {
#ifdef RANGEFUSE_HAVE_ATFORK
    static const bool installed = ::pthread_atfork(prepare, parent, child) == 0;
    (void)installed;
#endif
  }
};

ForkSafeMutex::ForkSafeMutex() {
  ForkHandlers::install();
  ForkRegistry& r = fork_registry();
  const std::lock_guard<std::mutex> lock(r.guard);
  r.live.push_back(this);
}

ForkSafeMutex::~ForkSafeMutex() {
  ForkRegistry& r = fork_registry();
  const std::lock_guard<std::mutex> lock(r.guard);
  r.live.erase(std::remove(r.live.begin(), r.live.end(), this), r.live.end());
}

}  // namespace rangefuse::bindings
