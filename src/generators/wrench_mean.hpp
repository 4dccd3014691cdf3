// The mean of a run of wrench readings, oldest first: what WrenchBias (the offset) and SteadyWrench
// (a steady contact) both take. Private to the generators layer.
#pragma once

#include <deque>

#include "contactfuse/generators/sensor_frame.hpp"

namespace contactfuse {

/// Summed afresh in order, then divided: a running sum would carry rounding through a long log.
/// `run` is not empty.
inline Wrench mean_of(const std::deque<Wrench>& run) {
  Wrench sum;
  for (const Wrench& w : run) sum.force_n += w.force_n, sum.torque_nm += w.torque_nm;
  const double n = static_cast<double>(run.size());
  return {sum.force_n / n, sum.torque_nm / n};
}

}  // namespace contactfuse
