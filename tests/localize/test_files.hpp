#pragma once
// Shared by the localization tests that write files and check refusals: a path under the
// temporary directory, unique to this test process, and the message of the trafficloc::Error
// a call must throw.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "trafficloc/core/error.hpp"

namespace trafficloc::test {

// <temp>/trafficloc_test_<pid>/<name>; the folder is created.
inline std::filesystem::path temp_file(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("trafficloc_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

// The message of the trafficloc::Error that f throws; a test failure (and "") when it throws none.
inline std::string expect_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a trafficloc::Error";
  return {};
}

}  // namespace trafficloc::test
