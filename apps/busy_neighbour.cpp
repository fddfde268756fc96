#include "busy_neighbour.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "trafficloc/core/error.hpp"

namespace trafficloc::cli {

BusyNeighbour::BusyNeighbour(unsigned max_seconds) {
  pid_ = fork();
  TL_CHECK(pid_ >= 0, "bench: cannot start the busy neighbour process: " << std::strerror(errno));
  if (pid_ == 0) {
    alarm(max_seconds);  // SIGALRM ends the child even if the parent is killed
    volatile unsigned long x = 0;
    for (;;) x = x + 1;
  }
  // Let it get going before anything is timed.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
}

BusyNeighbour::~BusyNeighbour() {
  if (pid_ <= 0) return;
  kill(pid_, SIGKILL);
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
}

}  // namespace trafficloc::cli
