#include "thread_pool.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__unix__) || defined(__APPLE__)
#include <pthread.h>
#include <unistd.h>
#define RANGEFUSE_HAVE_GETPID 1
#endif

namespace rangefuse::engine {
namespace {

long process_id() {
#ifdef RANGEFUSE_HAVE_GETPID
  return static_cast<long>(::getpid());
#else
  return 0;
#endif
}

// A batch: tasks are claimed by index until none is left.
struct Job {
  const std::function<void(std::size_t)>* task{nullptr};
  std::size_t count{0};
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> finished{0};
  std::mutex error_mutex;
  std::exception_ptr error;

  void work() {
    for (std::size_t i = next.fetch_add(1); i < count; i = next.fetch_add(1)) {
      try {
        (*task)(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
      finished.fetch_add(1);
    }
  }
};

// Guards the process's pool pointer. fork() copies a mutex in whatever state
// another thread left it, so the fork handlers take it around every fork: the
// child starts with it free, whichever thread was inside instance().
std::mutex& pool_guard() {
  static std::mutex guard;
  return guard;
}

#ifdef RANGEFUSE_HAVE_GETPID
const bool fork_handlers_installed = [] {
  auto lock = [] { pool_guard().lock(); };
  auto unlock = [] { pool_guard().unlock(); };
  return ::pthread_atfork(lock, unlock, unlock) == 0;
}();
#endif

// Workers sleep until a job is posted; `busy` admits one caller at a time. The
// pool is never destroyed (idle threads at exit are harmless; joining them from
// a static destructor is not), and a forked child builds a new one, since fork
// copies no threads (the parent's pool, its mutexes possibly held by threads
// the child does not have, is left untouched).
class Pool {
 public:
  static Pool& instance() {
    static Pool* pool = nullptr;
    const std::lock_guard<std::mutex> lock(pool_guard());
    if (pool == nullptr || pool->owner_ != process_id()) pool = new Pool();  // the stale one is left behind
    return *pool;
  }

  void run(std::size_t count, std::size_t threads, const std::function<void(std::size_t)>& task) {
    Job job;
    job.task = &task;
    job.count = count;
    const std::size_t helpers = std::min(threads, count) - 1;
    std::unique_lock<std::mutex> busy(busy_, std::try_to_lock);
    if (helpers > 0 && busy.owns_lock()) {
      grow(helpers);
      post(&job, helpers);
      job.work();
      wait_done(job);
    } else {
      job.work();
    }
    if (job.error) std::rethrow_exception(job.error);
  }

 private:
  Pool() : owner_(process_id()) {}

  void grow(std::size_t helpers) {
    while (workers_.size() < helpers) workers_.emplace_back([this] { loop(); });
  }

  void post(Job* job, std::size_t helpers) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      job_ = job;
      wanted_ = helpers;
      ++generation_;
    }
    wake_.notify_all();
  }

  // Returns once every task has run and no helper still holds the job.
  void wait_done(Job& job) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return job.finished.load() == job.count && active_ == 0; });
    job_ = nullptr;
  }

  void loop() {
    std::size_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return generation_ != seen; });
      seen = generation_;
      if (job_ == nullptr || wanted_ == 0) continue;
      --wanted_;
      ++active_;
      Job* job = job_;
      lock.unlock();
      job->work();
      lock.lock();
      --active_;
      done_.notify_all();
    }
  }

  long owner_;
  std::mutex busy_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
  Job* job_{nullptr};
  std::size_t wanted_{0}, active_{0}, generation_{0};
};

}  // namespace

std::size_t thread_cap() {
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  return std::min(max_threads, oversubscription * cores);
}

ThreadSetting thread_setting() {
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t cap = thread_cap();
  const char* text = std::getenv("RANGEFUSE_NUM_THREADS");
  if (text == nullptr) return {cores, ThreadEnv::unset, nullptr};
  // Optional blanks around decimal digits, nothing else: "3.5", "-3", "0x10", "abc" are not counts.
  const char* p = text;
  while (std::isspace(static_cast<unsigned char>(*p))) ++p;
  if (*p == '\0') return {cores, ThreadEnv::unset, nullptr};  // set but empty: as if unset
  if (*p == '+') ++p;
  const char* digits = p;
  std::size_t value = 0;
  bool big = false;
  for (; std::isdigit(static_cast<unsigned char>(*p)); ++p) {
    value = value * 10 + static_cast<std::size_t>(*p - '0');
    big = big || value > cap;
    if (big) value = cap + 1;  // no overflow however long the number
  }
  const bool any = p != digits;
  while (std::isspace(static_cast<unsigned char>(*p))) ++p;
  if (!any || *p != '\0' || value < 1) return {cores, ThreadEnv::invalid, text};
  if (big) return {cap, ThreadEnv::capped, text};
  return {value, ThreadEnv::valid, text};
}

void parallel_for(std::size_t count, std::size_t threads, const std::function<void(std::size_t)>& task) {
  if (count == 0) return;
  Pool::instance().run(count, std::max<std::size_t>(threads, 1), task);
}

}  // namespace rangefuse::engine
