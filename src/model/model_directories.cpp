#include "trafficloc/model/model_directories.hpp"

#include <dlfcn.h>

namespace trafficloc::model {

std::vector<std::filesystem::path> model_directories() {
  namespace fs = std::filesystem;
  std::vector<fs::path> dirs;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path().parent_path() / "models");
    dirs.push_back(exe.parent_path().parent_path() / "share" / "trafficloc" / "models");
  }
  // The object file this function is in: the executable, or the installed shared library.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&model_directories), &info) && info.dli_fname) {
    const fs::path lib = fs::absolute(info.dli_fname, ec);
    if (!ec) dirs.push_back(lib.parent_path().parent_path() / "share" / "trafficloc" / "models");
  }
  dirs.push_back(fs::path(TRAFFICLOC_SOURCE_DIR) / "models");
  return dirs;
}

}  // namespace trafficloc::model
