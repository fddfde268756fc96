#pragma once
// A bounded busy process beside a benchmark: what an edge box's other programs do to our threads.
#include <sys/types.h>

namespace trafficloc::cli {

// Forks a child that spins on one core until this object is destroyed (or, should the parent
// die without stopping it, for at most `max_seconds`).
class BusyNeighbour {
 public:
  explicit BusyNeighbour(unsigned max_seconds = 900);
  ~BusyNeighbour();
  BusyNeighbour(const BusyNeighbour&) = delete;
  BusyNeighbour& operator=(const BusyNeighbour&) = delete;

 private:
  pid_t pid_ = -1;
};

}  // namespace trafficloc::cli
