#pragma once
// A small option parser shared by the subcommands: --name value, --name=value and flags.
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace trafficloc::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;  // without dashes
  std::string help;
  bool takes_value = true;
  std::string default_value;  // shown in --help; empty for none
};

class ArgParser {
 public:
  ArgParser(std::string usage, std::vector<OptionSpec> options);

  // Throws UsageError on unknown options or missing values. Returns false if --help was given
  // (help text already printed).
  bool parse(const std::vector<std::string>& args);

  bool has(const std::string& name) const;
  std::string get(const std::string& name) const;  // value or the default
  std::optional<std::string> value(const std::string& name) const;
  int get_int(const std::string& name) const;
  double get_double(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }
  std::string help() const;

 private:
  const OptionSpec* find(const std::string& name) const;
  std::string usage_;
  std::vector<OptionSpec> options_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
};

}  // namespace trafficloc::cli
