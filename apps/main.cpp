// trafficloc: localize traffic cameras in LiDAR maps. Dispatches to the registered subcommands.
#include <algorithm>
#include <exception>
#include <iostream>
#include <sstream>

#include "args.hpp"
#include "command.hpp"

namespace trafficloc::cli {

std::vector<Command>& command_registry() {
  static std::vector<Command> commands;
  return commands;
}

namespace {

std::vector<std::string> split_words(const std::string& s) {
  std::istringstream is(s);
  std::vector<std::string> words;
  for (std::string w; is >> w;) words.push_back(w);
  return words;
}

// Messages end up on one line of stderr.
std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  for (std::size_t i; (i = s.find('\n')) != std::string::npos;) s.replace(i, 1, "; ");
  return s;
}

void print_help() {
  auto commands = command_registry();
  std::sort(commands.begin(), commands.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  std::cout << "trafficloc: localize traffic cameras in 3D LiDAR maps\n\n"
               "Usage: trafficloc <command> [options]   (trafficloc <command> --help for more)\n\n"
               "Commands:\n";
  for (const auto& c : commands) {
    std::string left = "  " + c.name;
    std::cout << left;
    for (size_t i = left.size(); i < 22; ++i) std::cout << ' ';
    std::cout << ' ' << c.summary << "\n";
  }
  std::cout << "\nEnvironment:\n"
               "  TRAFFICLOC_DEVICE       Vulkan device index or name substring\n"
               "  TRAFFICLOC_VALIDATION   1 enables the Khronos validation layer\n";
}

}  // namespace
}  // namespace trafficloc::cli

int main(int argc, char** argv) {
  using namespace trafficloc::cli;
  Args args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
    print_help();
    return args.empty() ? 2 : 0;
  }
  // Longest command name that is a prefix of the arguments.
  const Command* best = nullptr;
  size_t best_words = 0;
  for (const auto& c : command_registry()) {
    auto words = split_words(c.name);
    if (words.size() > args.size() || words.size() <= best_words) continue;
    if (std::equal(words.begin(), words.end(), args.begin())) {
      best = &c;
      best_words = words.size();
    }
  }
  if (!best) {
    // A group of commands ("bench", "model") without one of its own words after it.
    std::string group;
    for (const auto& c : command_registry()) {
      const auto words = split_words(c.name);
      if (words.size() > 1 && words[0] == args[0]) group += (group.empty() ? "" : ", ") + c.name;
    }
    if (group.empty()) {
      std::cerr << "trafficloc: unknown command '" << args[0] << "' (see trafficloc --help)\n";
    } else if (args.size() > 1 && (args[1] == "-h" || args[1] == "--help")) {
      std::cout << "trafficloc " << args[0] << " commands: " << group << "\n";
      return 0;
    } else {
      std::cerr << "trafficloc: unknown command '" << args[0] << (args.size() > 1 ? " " + args[1] : std::string())
                << "' (" << group << "; see trafficloc --help)\n";
    }
    return 2;
  }
  try {
    return best->run(Args(args.begin() + static_cast<long>(best_words), args.end()));
  } catch (const UsageError& e) {
    std::cerr << "trafficloc " << best->name << ": " << one_line(e.what()) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "trafficloc " << best->name << ": error: " << one_line(e.what()) << "\n";
    return 1;
  }
}
