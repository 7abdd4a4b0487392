// A mutex that fork() leaves usable in the child. fork copies a mutex in
// whatever state another thread left it; a tracker's mutex held by a thread
// inside an update would then be held for ever in the child, whose own update
// never returns. Every ForkSafeMutex is registered, and the fork handlers
// (pthread_atfork) take them all before fork and free them after it in both
// processes: the child starts with each one free and with the state that the
// last update left whole. A mutex that stays busy for longer than
// fork_wait_seconds (a thread stopped inside it) is not waited for: the child
// gets it anew, free.
#pragma once

#include <mutex>

namespace rangefuse::bindings {

constexpr double fork_wait_seconds = 5.0;

class ForkSafeMutex {
 public:
  ForkSafeMutex();
  ~ForkSafeMutex();
  ForkSafeMutex(const ForkSafeMutex&) = delete;
  ForkSafeMutex& operator=(const ForkSafeMutex&) = delete;

  void lock() { mutex_.lock(); }
  void unlock() { mutex_.unlock(); }
  bool try_lock() { return mutex_.try_lock(); }

 private:
  friend struct ForkHandlers;
  std::mutex mutex_;
  bool held_for_fork_{false};  // taken by the prepare handler (under the registry's lock)
};

}  // namespace rangefuse::bindings
