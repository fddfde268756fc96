#include "entry_support.hpp"

#include <pcl/console/print.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/core/utils/logger.hpp>
#include <stdexcept>

namespace trafficloc::fuzz {

namespace fs = std::filesystem;

std::string g_last_error;

const std::string& last_error() { return g_last_error; }

// A folder of this process for the files the entries write: in memory (/dev/shm) when there
// is one. Removed at exit.
const fs::path& scratch_dir() {
  static const fs::path dir = [] {
    std::error_code ec;
    fs::path base = fs::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0 ? fs::path("/dev/shm")
                                                                                          : fs::temp_directory_path();
    fs::path d = base / ("trafficloc-fuzz-" + std::to_string(::getpid()));
    fs::remove_all(d, ec);
    fs::create_directories(d);
    // The readers print their own complaints about bad files; the entries only need the result.
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    std::atexit([] {
      std::error_code e;
      fs::remove_all(scratch_dir(), e);
    });
    return d;
  }();
  return dir;
}

std::string write_file(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const fs::path p = scratch_dir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  if (size) out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) throw std::runtime_error("fuzz entry: cannot write " + p.string());
  return p.string();
}

}  // namespace trafficloc::fuzz
