#pragma once
// The process's CPU time, for the runs' CPU caps and reports (not
// installed: shared by plugin/simbody's runs).

#include <ctime>

namespace flexcrank::simbody::internal {

inline double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

}  // namespace flexcrank::simbody::internal
