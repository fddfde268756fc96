#include "args.hpp"

#include <iostream>
#include <sstream>

namespace trafficloc::cli {

ArgParser::ArgParser(std::string usage, std::vector<OptionSpec> options)
    : usage_(std::move(usage)), options_(std::move(options)) {}

const OptionSpec* ArgParser::find(const std::string& name) const {
  for (const auto& o : options_)
    if (o.name == name) return &o;
  return nullptr;
}

bool ArgParser::parse(const std::vector<std::string>& args) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::cout << help();
      return false;
    }
    if (a.rfind("--", 0) != 0 || a.size() == 2) {
      positional_.push_back(a);
      continue;
    }
    std::string name = a.substr(2), val;
    bool inline_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      val = name.substr(eq + 1);
      name = name.substr(0, eq);
      inline_value = true;
    }
    const OptionSpec* spec = find(name);
    if (!spec) throw UsageError("unknown option --" + name + " (see --help)");
    if (spec->takes_value) {
      if (!inline_value) {
        if (i + 1 >= args.size()) throw UsageError("option --" + name + " needs a value");
        val = args[++i];
      }
    } else if (inline_value) {
      throw UsageError("option --" + name + " takes no value");
    }
    values_[name] = val;
  }
  return true;
}

bool ArgParser::has(const std::string& name) const { return values_.count(name) > 0; }

std::optional<std::string> ArgParser::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string ArgParser::get(const std::string& name) const {
  if (auto v = value(name)) return *v;
  const OptionSpec* spec = find(name);
  return spec ? spec->default_value : std::string();
}

int ArgParser::get_int(const std::string& name) const {
  const std::string s = get(name);
  try {
    size_t pos = 0;
    int v = std::stoi(s, &pos);
    if (pos != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    throw UsageError("option --" + name + " expects an integer, got '" + s + "'");
  }
}

double ArgParser::get_double(const std::string& name) const {
  const std::string s = get(name);
  try {
    size_t pos = 0;
    double v = std::stod(s, &pos);
    if (pos != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    throw UsageError("option --" + name + " expects a number, got '" + s + "'");
  }
}

std::string ArgParser::help() const {
  std::ostringstream os;
  os << usage_ << "\n\nOptions:\n";
  for (const auto& o : options_) {
    std::string left = "  --" + o.name + (o.takes_value ? " VALUE" : "");
    os << left;
    for (size_t i = left.size(); i < 28; ++i) os << ' ';
    os << ' ' << o.help;
    if (!o.default_value.empty()) os << " (default: " << o.default_value << ")";
    os << "\n";
  }
  os << "  --help                       show this help\n";
  return os.str();
}

}  // namespace trafficloc::cli
