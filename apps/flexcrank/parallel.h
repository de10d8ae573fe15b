#pragma once
// Work over many points on every core, with a progress bar on a terminal.

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace flexcrank::cli {

/// A progress bar on stderr when it is a terminal and there are at least 50
/// points; silent otherwise. step() may be called from several threads.
class Progress {
 public:
  explicit Progress(long total) : total_(total), tty_(::isatty(2) && total >= 50) {}
  void step() {
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    if (!tty_) return;
    const int pct = static_cast<int>(100 * done_ / total_);
    if (pct == last_ && done_ != total_) return;
    last_ = pct;
    const int bar = pct * 30 / 100;
    std::fprintf(stderr, "\r[%.*s%*s] %3d%% (%ld/%ld points)", bar, "##############################", 30 - bar, "", pct,
                 done_, total_);
    if (done_ == total_) std::fprintf(stderr, "\n");
  }

 private:
  long total_, done_ = 0;
  int last_ = -1;
  bool tty_;
  std::mutex mutex_;
};

/// Runs fn(i) for i = 0..n-1 on every core; the first exception (in index
/// order) is rethrown after all threads have joined.
template <class Fn>
void parallel_for(int n, Fn fn) {
  const int threads = std::max(1, std::min<int>(n, static_cast<int>(std::thread::hardware_concurrency())));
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
