#include "trafficloc/vk/profiler.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "trafficloc/core/error.hpp"

namespace trafficloc::vk {

void Profiler::add(ProfileEvent e) { events_.push_back(std::move(e)); }
void Profiler::reset() { events_.clear(); }

double Profiler::total_us() const {
  double t = 0;
  for (const auto& e : events_) t += e.duration_us;
  return t;
}

std::vector<KernelStats> Profiler::table() const {
  std::map<std::string, KernelStats> by_name;
  for (const auto& e : events_) {
    auto& s = by_name[e.name];
    s.name = e.name;
    ++s.calls;
    s.total_us += e.duration_us;
  }
  std::vector<KernelStats> rows;
  for (auto& [name, s] : by_name) rows.push_back(s);
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.total_us > b.total_us; });
  return rows;
}

std::string Profiler::format_table() const {
  const auto rows = table();
  const double total = total_us();
  size_t w = 6;
  for (const auto& r : rows) w = std::max(w, r.name.size());
  std::ostringstream os;
  char line[512];
  std::snprintf(line, sizeof line, "%-*s %8s %12s %10s %7s\n", int(w), "kernel", "calls", "total us", "mean us", "share");
  os << line;
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line, "%-*s %8llu %12.1f %10.2f %6.1f%%\n", int(w), r.name.c_str(),
                  static_cast<unsigned long long>(r.calls), r.total_us, r.mean_us(),
                  total > 0 ? 100.0 * r.total_us / total : 0.0);
    os << line;
  }
  std::snprintf(line, sizeof line, "%-*s %8zu %12.1f\n", int(w), "total", events_.size(), total);
  os << line;
  return os.str();
}

namespace {
std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o;
}
}  // namespace

void Profiler::write_chrome_trace(const std::string& path) const {
  std::ofstream f(path);
  TL_CHECK(f, "cannot write the profile trace to '" << path << "'");
  f << "{\"displayTimeUnit\":\"ms\",\"traceEvents\":[\n";
  f << "{\"name\":\"process_name\",\"ph\":\"M\",\"pid\":1,\"args\":{\"name\":\"trafficloc vulkan\"}}";
  for (const auto& e : events_) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "\"ts\":%.3f,\"dur\":%.3f", e.start_us, e.duration_us);
    f << ",\n{\"name\":\"" << json_escape(e.name) << "\",\"cat\":\"dispatch\",\"ph\":\"X\",\"pid\":1,\"tid\":1,"
      << buf << ",\"args\":{\"submit\":" << e.submit << "}}";
  }
  f << "\n]}\n";
  TL_CHECK(f.good(), "error while writing the profile trace to '" << path << "'");
}

}  // namespace trafficloc::vk
