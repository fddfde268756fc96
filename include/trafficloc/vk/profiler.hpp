#pragma once
// Per-dispatch GPU timings from timestamp queries: a per-kernel table and a Chrome trace-event
// JSON file (opens in Perfetto or chrome://tracing). Filled by vk::Context when profiling is on.
#include <cstdint>
#include <string>
#include <vector>

namespace trafficloc::vk {

struct KernelStats {
  std::string name;
  uint64_t calls = 0;
  double total_us = 0;
  double mean_us() const { return calls ? total_us / double(calls) : 0.0; }
};

struct ProfileEvent {
  std::string name;
  double start_us = 0;  // device time, relative to the first recorded event
  double duration_us = 0;
  uint64_t submit = 0;  // which submission it belonged to
};

class Profiler {
 public:
  void add(ProfileEvent e);
  void reset();
  const std::vector<ProfileEvent>& events() const { return events_; }
  double total_us() const;
  // One row per kernel name, most expensive first.
  std::vector<KernelStats> table() const;
  // Text table: name, calls, total us, mean us, share of the total.
  std::string format_table() const;
  // Throws trafficloc::Error when the file cannot be written.
  void write_chrome_trace(const std::string& path) const;

 private:
  std::vector<ProfileEvent> events_;
};

}  // namespace trafficloc::vk
