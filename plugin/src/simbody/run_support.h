#pragma once
// What plugin/simbody's runs share (not installed): the process's CPU time
// for their caps and reports, a number as their messages print it, and a
// vector's check for NaN and Inf.

#include <cmath>
#include <ctime>
#include <string>

#include <SimTKcommon.h>

#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::simbody::internal {

inline double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

/// v to 6 significant digits, as every run's messages print a number.
inline std::string fmt(double v) {
  return model::format_significant(v, 6);
}

/// No entry of v is NaN or Inf.
inline bool finite(const SimTK::Vector& v) {
  for (int i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

}  // namespace flexcrank::simbody::internal
