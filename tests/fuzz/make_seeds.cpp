// trafficloc_fuzz_seeds OUT [TARGET...]: writes the seed corpus of each fuzz target (all when
// none is named) to OUT/<target>/, valid files and slightly broken ones (names "broken_*").
// Built with TRAFFICLOC_FUZZ_FILE_SEEDS_ONLY (trafficloc_fuzz_file_seeds), it knows only the
// data-file targets and needs none of the network code.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "fuzz_entries.hpp"
#include "seeds.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc < 2) {
    std::cerr << "usage: trafficloc_fuzz_seeds OUT [TARGET...]\n";
    return 2;
  }
  try {
    std::vector<std::string> targets(argv + 2, argv + argc);
#ifdef TRAFFICLOC_FUZZ_FILE_SEEDS_ONLY
    const auto& all = trafficloc::fuzz::file_target_names();
    const auto make = trafficloc::fuzz::make_file_seeds;
#else
    const auto& all = trafficloc::fuzz::target_names();
    const auto make = trafficloc::fuzz::make_seeds;
#endif
    if (targets.empty()) targets = all;
    const fs::path out = argv[1];
    for (const std::string& t : targets) {
      const fs::path dir = out / t;
      fs::create_directories(dir);
      const auto seeds = make(t, out.string());
      for (const auto& s : seeds) {
        std::ofstream f(dir / s.name, std::ios::binary | std::ios::trunc);
        f.write(reinterpret_cast<const char*>(s.bytes.data()), static_cast<std::streamsize>(s.bytes.size()));
        if (!f) throw std::runtime_error("cannot write " + (dir / s.name).string());
      }
      std::cout << dir.string() << ": " << seeds.size() << " seeds\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "trafficloc_fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
