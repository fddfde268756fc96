#include "args.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <system_error>

namespace trafficloc::cli {

namespace fs = std::filesystem;

OptionSpec flag_option(std::string name, std::string help) {
  OptionSpec o;
  o.name = std::move(name);
  o.help = std::move(help);
  o.takes_value = false;
  return o;
}

OptionSpec integer_option(std::string name, std::string help, std::string default_value, long long min, long long max) {
  OptionSpec o;
  o.name = std::move(name);
  o.help = std::move(help);
  o.default_value = std::move(default_value);
  o.kind = ValueKind::integer;
  o.int_min = min;
  o.int_max = max;
  return o;
}

OptionSpec number_option(std::string name, std::string help, std::string default_value, double min, double max) {
  OptionSpec o;
  o.name = std::move(name);
  o.help = std::move(help);
  o.default_value = std::move(default_value);
  o.kind = ValueKind::number;
  o.num_min = min;
  o.num_max = max;
  return o;
}

OptionSpec positive_number_option(std::string name, std::string help, std::string default_value, double max) {
  OptionSpec o = number_option(std::move(name), std::move(help), std::move(default_value), 0, max);
  o.num_min_exclusive = true;
  return o;
}

OptionSpec choice_option(std::string name, std::string help, std::string default_value,
                         std::vector<std::string> choices) {
  OptionSpec o;
  o.name = std::move(name);
  o.help = std::move(help);
  o.default_value = std::move(default_value);
  o.kind = ValueKind::choice;
  o.choices = std::move(choices);
  return o;
}

OptionSpec threads_option(std::string help, std::string default_value) {
  return integer_option("threads", std::move(help), std::move(default_value), 0, 256);
}

// ---- strict conversions ----------------------------------------------------------------------

std::optional<long long> parse_integer(std::string_view text) {
  long long v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return v;
}

std::optional<double> parse_number(std::string_view text) {
  double v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v, std::chars_format::general);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

namespace {

std::string in_quotes(const std::string& s) { return "'" + s + "'"; }

std::string integer_range_text(long long min, long long max) {
  const bool no_min = min == LLONG_MIN || min == INT_MIN, no_max = max == LLONG_MAX || max == INT_MAX;
  if (no_min && no_max) return "";
  if (no_max) return " >= " + std::to_string(min);
  if (no_min) return " <= " + std::to_string(max);
  return " in " + std::to_string(min) + ".." + std::to_string(max);
}

std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string number_range_text(double min, double max, bool min_exclusive) {
  const bool no_min = std::isinf(min), no_max = std::isinf(max);
  if (no_min && no_max) return "";
  if (no_max) return (min_exclusive ? " > " : " >= ") + number_text(min);
  if (no_min) return " <= " + number_text(max);
  return " in " + std::string(min_exclusive ? "(" : "[") + number_text(min) + ", " + number_text(max) + "]";
}

std::string choices_text(const std::vector<std::string>& choices) {
  std::string s;
  for (std::size_t i = 0; i < choices.size(); ++i)
    s += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
  return s;
}

}  // namespace

long long integer_value(const std::string& text, const std::string& option, long long min, long long max) {
  const auto v = parse_integer(text);
  if (!v || *v < min || *v > max)
    throw UsageError("--" + option + " expects an integer" + integer_range_text(min, max) + ", got " + in_quotes(text));
  return *v;
}

double number_value(const std::string& text, const std::string& option, double min, double max, bool min_exclusive) {
  const auto v = parse_number(text);
  if (!v || *v < min || (min_exclusive && *v == min) || *v > max)
    throw UsageError("--" + option + " expects a number" + number_range_text(min, max, min_exclusive) + ", got " +
                     in_quotes(text));
  return *v;
}

std::vector<std::string> list_value(const std::string& text, const std::string& option) {
  std::vector<std::string> items;
  std::size_t pos = 0;
  while (true) {
    const std::size_t end = std::min(text.find(',', pos), text.size());
    items.push_back(text.substr(pos, end - pos));
    if (items.back().empty())
      throw UsageError("--" + option + " expects a comma-separated list, got " + in_quotes(text));
    if (end == text.size()) break;
    pos = end + 1;
  }
  return items;
}

std::vector<std::string> choice_list_value(const std::string& text, const std::string& option,
                                           const std::vector<std::string>& choices) {
  std::vector<std::string> items = list_value(text, option);
  for (const auto& item : items)
    if (std::find(choices.begin(), choices.end(), item) == choices.end())
      throw UsageError("--" + option + " expects a comma-separated list of " + choices_text(choices) + ", got " +
                       in_quotes(item));
  return items;
}

std::vector<double> number_list_value(const std::string& text, const std::string& option) {
  std::vector<double> v;
  std::size_t pos = 0;
  while (true) {
    const std::size_t end = std::min(text.find(',', pos), text.size());
    const auto x = parse_number(std::string_view(text).substr(pos, end - pos));
    if (!x) throw UsageError("--" + option + " expects comma-separated numbers, got " + in_quotes(text));
    v.push_back(*x);
    if (end == text.size()) break;
    pos = end + 1;
  }
  return v;
}

std::vector<long long> dims_value(const std::string& text, const std::string& option, std::size_t count, long long min,
                                  long long max, const std::string& example) {
  std::vector<long long> v;
  std::size_t pos = 0;
  while (true) {
    const std::size_t end = std::min(text.find('x', pos), text.size());
    const auto x = parse_integer(std::string_view(text).substr(pos, end - pos));
    if (!x || *x < min || *x > max || v.size() == count) {
      v.clear();
      break;
    }
    v.push_back(*x);
    if (end == text.size()) break;
    pos = end + 1;
  }
  if (v.size() != count)
    throw UsageError("--" + option + " expects " + example + " (each in " + std::to_string(min) + ".." +
                     std::to_string(max) + "), got " + in_quotes(text));
  return v;
}

// ---- the parser --------------------------------------------------------------------------------

ArgParser::ArgParser(std::string usage, std::vector<OptionSpec> options, Positionals positionals)
    : usage_(std::move(usage)), options_(std::move(options)), positionals_(std::move(positionals)) {}

const OptionSpec* ArgParser::find(const std::string& name) const {
  for (const auto& o : options_)
    if (o.name == name) return &o;
  return nullptr;
}

const OptionSpec& ArgParser::spec(const std::string& name) const {
  const OptionSpec* s = find(name);
  if (!s) throw std::logic_error("option --" + name + " is not declared by this command");
  return *s;
}

void ArgParser::check_value(const OptionSpec& s, const std::string& value) const {
  switch (s.kind) {
    case ValueKind::text:
      break;
    case ValueKind::integer:
      integer_value(value, s.name, s.int_min, s.int_max);
      break;
    case ValueKind::number:
      number_value(value, s.name, s.num_min, s.num_max, s.num_min_exclusive);
      break;
    case ValueKind::choice:
      if (std::find(s.choices.begin(), s.choices.end(), value) == s.choices.end())
        throw UsageError("--" + s.name + " expects " + choices_text(s.choices) + ", got " + in_quotes(value));
      break;
  }
}

bool ArgParser::parse(const std::vector<std::string>& args) {
  bool options_done = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (!options_done && (a == "-h" || a == "--help")) {
      std::cout << help();
      return false;
    }
    if (options_done || a.size() < 2 || a[0] != '-') {
      positional_.push_back(a);
      continue;
    }
    if (a == "--") {  // the rest are positional arguments
      options_done = true;
      continue;
    }
    if (a[1] != '-') {
      if (parse_number(a)) {  // "-5" is a (stray) number, not an option
        positional_.push_back(a);
        continue;
      }
      throw UsageError("unknown option " + a + " (see --help)");
    }
    std::string name = a.substr(2), val;
    bool inline_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      val = name.substr(eq + 1);
      name = name.substr(0, eq);
      inline_value = true;
    }
    const OptionSpec* s = find(name);
    if (!s) throw UsageError("unknown option --" + name + " (see --help)");
    if (values_.count(name)) throw UsageError("option --" + name + " given twice");
    if (s->takes_value) {
      if (!inline_value) {
        // "--out --quiet": a forgotten value, not a folder named "--quiet" (--out=--quiet is one).
        if (i + 1 >= args.size() || (args[i + 1].size() > 2 && args[i + 1].rfind("--", 0) == 0))
          throw UsageError("option --" + name + " needs a value");
        val = args[++i];
      }
      check_value(*s, val);
    } else if (inline_value) {
      throw UsageError("option --" + name + " takes no value");
    }
    values_[name] = val;
  }
  if (positional_.size() > positionals_.max)
    throw UsageError("unexpected argument " + in_quotes(positional_[positionals_.max]));
  if (positional_.size() < positionals_.min) throw UsageError("expected " + positionals_.what);
  return true;
}

bool ArgParser::has(const std::string& name) const {
  spec(name);
  return values_.count(name) > 0;
}

std::optional<std::string> ArgParser::value(const std::string& name) const {
  spec(name);
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string ArgParser::get(const std::string& name) const {
  if (auto v = value(name)) return *v;
  return spec(name).default_value;
}

long long ArgParser::get_integer(const std::string& name) const {
  const OptionSpec& s = spec(name);
  if (s.kind == ValueKind::integer) return integer_value(get(name), name, s.int_min, s.int_max);
  return integer_value(get(name), name);
}

int ArgParser::get_int(const std::string& name) const {
  const OptionSpec& s = spec(name);
  const long long lo = s.kind == ValueKind::integer ? std::max<long long>(s.int_min, INT_MIN) : INT_MIN;
  const long long hi = s.kind == ValueKind::integer ? std::min<long long>(s.int_max, INT_MAX) : INT_MAX;
  return int(integer_value(get(name), name, lo, hi));
}

double ArgParser::get_double(const std::string& name) const {
  const OptionSpec& s = spec(name);
  if (s.kind == ValueKind::integer) return double(get_integer(name));
  if (s.kind == ValueKind::number) return number_value(get(name), name, s.num_min, s.num_max, s.num_min_exclusive);
  return number_value(get(name), name);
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

// ---- outputs -----------------------------------------------------------------------------------

void check_output_file(const std::string& path, const std::string& option, bool overwrite) {
  if (path.empty()) return;
  if (fs::is_directory(path)) throw UsageError("--" + option + " " + path + " is a folder");
  if (fs::exists(path) && !overwrite)
    throw UsageError("--" + option + " " + path + " exists (use --force to overwrite)");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    throw UsageError("--" + option + " " + path + ": folder " + parent.string() + " does not exist");
}

std::optional<fs::path> missing_ancestor(const fs::path& dir) {
  if (dir.empty() || fs::exists(dir)) return std::nullopt;
  fs::path top = dir;
  for (fs::path cur = dir;;) {
    const fs::path parent = cur.parent_path();
    if (parent.empty() || parent == cur || fs::exists(parent)) break;
    top = cur = parent;
  }
  return top;
}

StagedOutputs::~StagedOutputs() {
  if (committed_) return;
  std::error_code ec;
  for (const auto& f : files_) fs::remove(f.first, ec);
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) fs::remove_all(*it, ec);
}

void StagedOutputs::create_folder(const fs::path& dir) {
  if (auto m = missing_ancestor(dir)) created_.push_back(*m);
  fs::create_directories(dir);
}

std::string StagedOutputs::staged(const fs::path& path) {
  const fs::path tmp = path.parent_path() /
                       (path.stem().string() + ".partial-" + std::to_string(::getpid()) + path.extension().string());
  files_.emplace_back(tmp, path);
  // Created now, so a folder that cannot be written fails before the command's work, naming the
  // user's path rather than the temporary one.
  std::ofstream probe(tmp);
  if (!probe) throw UsageError("cannot write " + path.string() + ": " + std::strerror(errno));
  return tmp.string();
}

void StagedOutputs::commit() {
  for (const auto& [tmp, final_path] : files_) {
    std::error_code ec;
    fs::rename(tmp, final_path, ec);
    if (ec) throw std::runtime_error("cannot write " + final_path.string() + ": " + ec.message());
  }
  committed_ = true;
}

}  // namespace trafficloc::cli
