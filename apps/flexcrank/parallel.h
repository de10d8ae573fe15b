#pragma once
// Work over many points on every core, with a progress bar on a terminal.

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace flexcrank::cli {

/// A progress bar on stderr when it is a terminal, drawn once the work has
/// taken more than two seconds (quick runs print nothing); silent otherwise.
/// step() and set() may be called from several threads.
class Progress {
 public:
  explicit Progress(long total, std::string unit = "points")
      : total_(std::max(1L, total)),
        unit_(std::move(unit)),
        tty_(::isatty(2) != 0),
        start_(std::chrono::steady_clock::now()) {}
  ~Progress() { finish(); }
  /// Ends the bar's line if one is drawn (before anything else is printed).
  void finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (drawn_ && done_ < total_) std::fprintf(stderr, "\n");
    drawn_ = false;
    tty_ = false;
  }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void step() { set(-1, 0); }
  /// done < 0: one more; total > 0: a new total (it grows to done anyway).
  void set(long done, long total = 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = done < 0 ? done_ + 1 : done;
    if (total > 0) total_ = total;
    total_ = std::max(total_, done_);
    if (!tty_ || std::chrono::steady_clock::now() - start_ < std::chrono::seconds(2)) return;
    const int pct = static_cast<int>(100 * done_ / total_);
    if (pct == last_ && done_ != total_) return;
    last_ = pct;
    drawn_ = true;
    const int bar = pct * 30 / 100;
    std::fprintf(stderr, "\r[%.*s%*s] %3d%% (%ld/%ld %s)", bar, "##############################", 30 - bar, "", pct,
                 done_, total_, unit_.c_str());
    if (done_ == total_) std::fprintf(stderr, "\n");
  }

 private:
  long total_, done_ = 0;
  std::string unit_;
  int last_ = -1;
  bool tty_, drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
};

/// The cores this process may run on (its affinity mask, so that `taskset`
/// and container limits are honoured), at least 1.
inline int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Runs fn(i) for i = 0..n-1 on every usable core; the first exception (in
/// index order) is rethrown after all threads have joined.
template <class Fn>
void parallel_for(int n, Fn fn) {
  const int threads = std::max(1, std::min(n, usable_cores()));
  std::vector<std::exception_ptr> errors(static_cast<size_t>(n));
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i; (i = next++) < n;) {
      try {
        fn(i);
      } catch (...) {
        errors[static_cast<size_t>(i)] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace flexcrank::cli
