#pragma once
// Command-line support shared by the subcommands.
//
// ArgParser reads --name value, --name=value and flags, strictly: an unknown option, an option
// given twice, a missing value, more or fewer positional arguments than the command takes, and
// a malformed or out-of-range number or an unknown choice are usage errors (one line on stderr,
// exit 2), found by parse() before the command does any work. Numbers are read whole with
// std::from_chars: no leading space or '+', no trailing characters, finite.
//
// StagedOutputs keeps a failed command from leaving partial output: files are written under
// temporary names and renamed into place at the end; folders the command created are removed
// when it fails.
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace trafficloc::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ValueKind { text, integer, number, choice };

struct OptionSpec {
  std::string name;  // without dashes
  std::string help;
  bool takes_value = true;
  std::string default_value = {};  // shown in --help; empty for none
  ValueKind kind = ValueKind::text;
  long long int_min = std::numeric_limits<long long>::min();  // integer: inclusive range
  long long int_max = std::numeric_limits<long long>::max();
  double num_min = -std::numeric_limits<double>::infinity();  // number: inclusive range...
  double num_max = std::numeric_limits<double>::infinity();
  bool num_min_exclusive = false;         // ...or (num_min, num_max]
  std::vector<std::string> choices = {};  // choice: the accepted values
};

OptionSpec flag_option(std::string name, std::string help);
OptionSpec integer_option(std::string name, std::string help, std::string default_value, long long min,
                          long long max = std::numeric_limits<int>::max());
OptionSpec number_option(std::string name, std::string help, std::string default_value, double min,
                         double max = std::numeric_limits<double>::infinity());
// A number > 0 (and <= max): learning rates, scales.
OptionSpec positive_number_option(std::string name, std::string help, std::string default_value,
                                  double max = std::numeric_limits<double>::infinity());
OptionSpec choice_option(std::string name, std::string help, std::string default_value,
                         std::vector<std::string> choices);
// --threads N for the commands that compute on the CPU (0: all cores).
OptionSpec threads_option(std::string help = "CPU backend threads (0: all cores)", std::string default_value = "0");

// How many positional arguments a command takes; `what` names them for the message when too
// few are given ("one DATASET folder").
struct Positionals {
  std::size_t min = 0, max = 0;
  std::string what;
};

class ArgParser {
 public:
  ArgParser(std::string usage, std::vector<OptionSpec> options, Positionals positionals = {});

  // Throws UsageError for anything it does not understand (see the top of this file). Returns
  // false if --help was given (help text already printed).
  bool parse(const std::vector<std::string>& args);

  bool has(const std::string& name) const;
  std::string get(const std::string& name) const;  // value or the default
  std::optional<std::string> value(const std::string& name) const;
  // The value or the default as a number, checked against the option's range; text options
  // are read strictly too (int: the range of int).
  long long get_integer(const std::string& name) const;
  int get_int(const std::string& name) const;
  double get_double(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }
  std::string help() const;

 private:
  const OptionSpec& spec(const std::string& name) const;  // std::logic_error if not declared
  const OptionSpec* find(const std::string& name) const;
  void check_value(const OptionSpec& spec, const std::string& value) const;
  std::string usage_;
  std::vector<OptionSpec> options_;
  Positionals positionals_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
};

// Strict conversions: the whole text must be the number. Nothing for "", " 1", "+1", "1x",
// "0x10", "1e3" (integer), "nan", "inf" or a value out of the type's range.
std::optional<long long> parse_integer(std::string_view text);
std::optional<double> parse_number(std::string_view text);

// The same for an option's value, throwing a UsageError that names the option and the text.
long long integer_value(const std::string& text, const std::string& option,
                        long long min = std::numeric_limits<long long>::min(),
                        long long max = std::numeric_limits<long long>::max());
double number_value(const std::string& text, const std::string& option,
                    double min = -std::numeric_limits<double>::infinity(),
                    double max = std::numeric_limits<double>::infinity(), bool min_exclusive = false);

// "a,b,c": the comma-separated items of an option's value; an empty item is a UsageError.
std::vector<std::string> list_value(const std::string& text, const std::string& option);
// Each item one of `choices`.
std::vector<std::string> choice_list_value(const std::string& text, const std::string& option,
                                           const std::vector<std::string>& choices);
// "1,2.5,-3": comma-separated finite numbers.
std::vector<double> number_list_value(const std::string& text, const std::string& option);
// "512x288" (count 2), "64x64x32" (count 3): `count` integers in [min, max] joined by 'x';
// `example` goes into the message.
std::vector<long long> dims_value(const std::string& text, const std::string& option, std::size_t count, long long min,
                                  long long max, const std::string& example);

// An output file named by an option: a UsageError if it exists (unless `overwrite`), is a
// folder, or its folder does not exist. Checked before the command does its work.
void check_output_file(const std::string& path, const std::string& option, bool overwrite);

// The outermost of `dir` and its parents that does not exist (what creating `dir` would
// create), or nothing if `dir` exists.
std::optional<std::filesystem::path> missing_ancestor(const std::filesystem::path& dir);

// The files and folders a command writes. Write each file to staged(path), a temporary name
// beside it with the same extension, created at once (call it before the work: a folder that
// cannot be written is a UsageError naming `path`); commit() renames them into place. Destroyed without
// commit() (the command failed), it removes the temporary files and the folders create_folder()
// created, and nothing that existed before.
class StagedOutputs {
 public:
  StagedOutputs() = default;
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  ~StagedOutputs();

  void create_folder(const std::filesystem::path& dir);
  std::string staged(const std::filesystem::path& path);
  void commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> files_;  // temporary, final
  std::vector<std::filesystem::path> created_;
  bool committed_ = false;
};

}  // namespace trafficloc::cli
