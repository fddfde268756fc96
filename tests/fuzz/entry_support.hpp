#pragma once
// What the fuzz entries share: a private scratch folder, writing the input there, and turning
// a trafficloc::Error into a false result.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "trafficloc/core/error.hpp"

namespace trafficloc::fuzz {

extern std::string g_last_error;

// A folder of this process (in /dev/shm when there is one), removed at exit.
const std::filesystem::path& scratch_dir();
// Writes the bytes to scratch_dir() / name and returns the path.
std::string write_file(const std::string& name, const std::uint8_t* data, std::size_t size);

// Runs fn; true when it returned, false when it threw trafficloc::Error (kept for
// last_error()). Other exceptions pass through.
template <class Fn>
bool guarded(Fn&& fn) {
  try {
    fn();
    g_last_error.clear();
    return true;
  } catch (const Error& e) {
    g_last_error = e.what();
    return false;
  }
}

}  // namespace trafficloc::fuzz
