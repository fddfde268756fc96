// The command-line parser (apps/args.cpp): strict numbers, lists and sizes, positional counts,
// and the staged outputs that keep a failed command from leaving files behind.
#include <gtest/gtest.h>
#include <unistd.h>

#include <climits>
#include <filesystem>
#include <fstream>

#include "args.hpp"

namespace fs = std::filesystem;
using namespace trafficloc::cli;

namespace {

// The message of the UsageError `f` throws ("" if it throws none).
template <class F>
std::string usage_error(F f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

ArgParser sample_parser(Positionals positionals = {}) {
  return ArgParser("usage",
                   {{"out", "folder", true, ""},
                    integer_option("runs", "runs", "5", 1),
                    threads_option(),
                    number_option("lr", "learning rate", "5e-4", 0),
                    number_option("hfov", "degrees", "", 1, 179),
                    choice_option("backend", "cpu or vulkan", "cpu", {"cpu", "vulkan"}),
                    flag_option("json", "json")},
                   positionals);
}

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("trafficloc_cli_args_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string read_file(const fs::path& p) {
  std::ifstream f(p);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

}  // namespace

TEST(cli_args, IntegersAreReadWhole) {
  EXPECT_EQ(parse_integer("5"), 5);
  EXPECT_EQ(parse_integer("-3"), -3);
  EXPECT_EQ(parse_integer("007"), 7);
  EXPECT_EQ(parse_integer("9223372036854775807"), LLONG_MAX);
  for (const char* bad : {"", "5x", " 5", "5 ", "+5", "1e3", "1.0", "0x10", "--5", "x", "9223372036854775808"})
    EXPECT_FALSE(parse_integer(bad).has_value()) << "'" << bad << "'";
}

TEST(cli_args, NumbersAreReadWholeAndFinite) {
  EXPECT_DOUBLE_EQ(*parse_number("5e-4"), 5e-4);
  EXPECT_DOUBLE_EQ(*parse_number("-1.25"), -1.25);
  EXPECT_DOUBLE_EQ(*parse_number("90"), 90.0);
  EXPECT_DOUBLE_EQ(*parse_number(".5"), 0.5);
  for (const char* bad :
       {"", "abc", "1.5.2", "1,5", " 1", "1 ", "+1", "90deg", "nan", "inf", "-inf", "1e999", "0x1p3", "e5"})
    EXPECT_FALSE(parse_number(bad).has_value()) << "'" << bad << "'";
}

TEST(cli_args, ValueErrorsNameTheOptionAndTheText) {
  EXPECT_EQ(integer_value("12", "runs", 1), 12);
  EXPECT_EQ(usage_error([] { integer_value("5x", "runs", 1); }), "--runs expects an integer >= 1, got '5x'");
  EXPECT_EQ(usage_error([] { integer_value("-3", "threads", 0, 256); }),
            "--threads expects an integer in 0..256, got '-3'");
  EXPECT_EQ(usage_error([] { integer_value("abc", "seed"); }), "--seed expects an integer, got 'abc'");
  EXPECT_DOUBLE_EQ(number_value("0.25", "lr", 0), 0.25);
  EXPECT_EQ(usage_error([] { number_value("abc", "lr", 0); }), "--lr expects a number >= 0, got 'abc'");
  EXPECT_EQ(usage_error([] { number_value("1.5", "frustum-threshold", 0, 1); }),
            "--frustum-threshold expects a number in [0, 1], got '1.5'");
}

TEST(cli_args, ListsNumberListsAndSizes) {
  EXPECT_EQ(list_value("a,b,c", "only"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(list_value("a", "only"), (std::vector<std::string>{"a"}));
  for (const char* bad : {"", "a,,b", "a,", ",a"})
    EXPECT_NE(usage_error([&] { list_value(bad, "only"); }).find("--only"), std::string::npos) << bad;
  EXPECT_EQ(choice_list_value("cpu,vulkan", "backends", {"cpu", "vulkan"}),
            (std::vector<std::string>{"cpu", "vulkan"}));
  EXPECT_EQ(usage_error([] {
              choice_list_value("cpu,gpu", "backends", {"cpu", "vulkan"});
            }),
            "--backends expects a comma-separated list of cpu or vulkan, got 'gpu'");

  EXPECT_EQ(number_list_value("1,-2.5,3e2", "prior"), (std::vector<double>{1, -2.5, 300}));
  EXPECT_EQ(usage_error([] { number_list_value("1,2,x", "prior"); }),
            "--prior expects comma-separated numbers, got '1,2,x'");
  for (const char* bad : {"", "1,,2", "1,2,", "1;2", "1,2 ", "1,nan"})
    EXPECT_FALSE(usage_error([&] { number_list_value(bad, "prior"); }).empty()) << bad;

  EXPECT_EQ(dims_value("512x288", "resolution", 2, 1, 8192, "WxH"), (std::vector<long long>{512, 288}));
  EXPECT_EQ(dims_value("1x2x3", "shapes", 3, 1, 100, "MxNxK"), (std::vector<long long>{1, 2, 3}));
  EXPECT_EQ(usage_error([] { dims_value("512x288junk", "resolution", 2, 1, 8192, "WIDTHxHEIGHT"); }),
            "--resolution expects WIDTHxHEIGHT (each in 1..8192), got '512x288junk'");
  for (const char* bad :
       {"", "512", "512x", "x288", "512x288x3", "0x288", "512x9000", "512X288", "512x-288", " 512x288"})
    EXPECT_FALSE(usage_error([&] { dims_value(bad, "resolution", 2, 1, 8192, "WxH"); }).empty()) << bad;
}

TEST(cli_args, ParsesOptionsAndTypedValues) {
  ArgParser p = sample_parser();
  ASSERT_TRUE(p.parse({"--runs", "3", "--lr=1e-3", "--json", "--out", "runs/a", "--threads", "0"}));
  EXPECT_EQ(p.get_int("runs"), 3);
  EXPECT_DOUBLE_EQ(p.get_double("lr"), 1e-3);
  EXPECT_TRUE(p.has("json"));
  EXPECT_EQ(p.get("out"), "runs/a");
  EXPECT_EQ(p.get("backend"), "cpu");  // the default
  EXPECT_FALSE(p.has("hfov"));
  EXPECT_TRUE(p.positional().empty());
}

TEST(cli_args, RejectsWhatItDoesNotUnderstand) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--nope"}, "unknown option --nope (see --help)"},
      {{"--nope=1"}, "unknown option --nope (see --help)"},
      {{"-x"}, "unknown option -x (see --help)"},
      {{"stray"}, "unexpected argument 'stray'"},
      {{"-5"}, "unexpected argument '-5'"},
      {{"--json", "--", "--runs"}, "unexpected argument '--runs'"},
      {{"--runs", "5x"}, "--runs expects an integer >= 1, got '5x'"},
      {{"--runs=0"}, "--runs expects an integer >= 1, got '0'"},
      {{"--runs", "99999999999"}, "--runs expects an integer >= 1, got '99999999999'"},
      {{"--threads", "-3"}, "--threads expects an integer in 0..256, got '-3'"},
      {{"--lr", "abc"}, "--lr expects a number >= 0, got 'abc'"},
      {{"--hfov", "200"}, "--hfov expects a number in [1, 179], got '200'"},
      {{"--backend", "gpu"}, "--backend expects cpu or vulkan, got 'gpu'"},
      {{"--runs", "3", "--runs", "4"}, "option --runs given twice"},
      {{"--runs"}, "option --runs needs a value"},
      {{"--out", "--json"}, "option --out needs a value"},
      {{"--json=yes"}, "option --json takes no value"},
  };
  for (const auto& c : cases) {
    // A named copy, not a structured binding: lambdas capture those only from C++20 compilers
    // newer than clang 14 (the fuzz build's).
    const auto& args = c.first;
    ArgParser p = sample_parser();
    EXPECT_EQ(usage_error([&] { p.parse(args); }), c.second) << args[0];
  }
}

TEST(cli_args, PositionalCounts) {
  {
    ArgParser p = sample_parser({1, 1, "one DATASET folder"});
    EXPECT_EQ(usage_error([&] { p.parse({"--json"}); }), "expected one DATASET folder");
  }
  {
    ArgParser p = sample_parser({1, 1, "one DATASET folder"});
    EXPECT_EQ(usage_error([&] { p.parse({"data", "extra"}); }), "unexpected argument 'extra'");
  }
  {
    ArgParser p = sample_parser({1, 2, "a DATASET folder"});
    ASSERT_TRUE(p.parse({"a", "--json", "b"}));
    EXPECT_EQ(p.positional(), (std::vector<std::string>{"a", "b"}));
  }
  {
    ArgParser p = sample_parser({1, 1, "one DATASET folder"});
    ASSERT_TRUE(p.parse({"--", "--odd-name"}));  // after "--" everything is positional
    EXPECT_EQ(p.positional(), (std::vector<std::string>{"--odd-name"}));
  }
}

TEST(cli_args, HelpStopsAndListsTheOptions) {
  ArgParser p = sample_parser();
  testing::internal::CaptureStdout();
  EXPECT_FALSE(p.parse({"--help"}));
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("--runs VALUE"), std::string::npos);
  EXPECT_NE(out.find("(default: 5)"), std::string::npos);
}

TEST(cli_args, GettersCheckDefaultsAndDeclaredNames) {
  ArgParser p = sample_parser();
  ASSERT_TRUE(p.parse({}));
  EXPECT_EQ(p.get_int("runs"), 5);
  EXPECT_EQ(p.get_int("threads"), 0);
  EXPECT_DOUBLE_EQ(p.get_double("lr"), 5e-4);
  EXPECT_DOUBLE_EQ(p.get_double("runs"), 5.0);
  EXPECT_THROW(p.get("typo"), std::logic_error);  // a command asking for an option it does not declare
  EXPECT_THROW(p.has("typo"), std::logic_error);
  ArgParser q("usage", {{"count", "a text option", true, "12x"}});
  ASSERT_TRUE(q.parse({}));
  EXPECT_EQ(usage_error([&] { q.get_int("count"); }), "--count expects an integer, got '12x'");
}

TEST(cli_args, OutputFileChecks) {
  const fs::path dir = temp_dir("check");
  write_file(dir / "old.json", "{}");
  EXPECT_EQ(usage_error([&] { check_output_file((dir / "new.json").string(), "json", false); }), "");
  EXPECT_NE(usage_error([&] { check_output_file((dir / "old.json").string(), "json", false); }).find("exists"),
            std::string::npos);
  EXPECT_EQ(usage_error([&] { check_output_file((dir / "old.json").string(), "json", true); }), "");
  EXPECT_NE(usage_error([&] { check_output_file(dir.string(), "json", true); }).find("is a folder"), std::string::npos);
  EXPECT_NE(
      usage_error([&] { check_output_file((dir / "no" / "x.json").string(), "json", true); }).find("does not exist"),
      std::string::npos);
  EXPECT_FALSE(missing_ancestor(dir).has_value());
  EXPECT_EQ(missing_ancestor(dir / "a" / "b" / "c"), dir / "a");
  fs::remove_all(dir);
}

TEST(cli_args, StagedOutputsAppearAtCommit) {
  const fs::path dir = temp_dir("commit");
  write_file(dir / "results.json", "old");
  {
    StagedOutputs out;
    out.create_folder(dir / "sub" / "deeper");
    const std::string a = out.staged(dir / "results.json"), b = out.staged(dir / "sub" / "deeper" / "cdf.png");
    EXPECT_EQ(fs::path(b).extension(), ".png");  // writers that pick the format by extension
    write_file(a, "new");
    write_file(b, "png");
    EXPECT_EQ(read_file(dir / "results.json"), "old");  // not yet
    EXPECT_FALSE(fs::exists(dir / "sub" / "deeper" / "cdf.png"));
    out.commit();
  }
  EXPECT_EQ(read_file(dir / "results.json"), "new");
  EXPECT_EQ(read_file(dir / "sub" / "deeper" / "cdf.png"), "png");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::recursive_directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 4u);  // results.json, sub, deeper, cdf.png: no temporaries left
  fs::remove_all(dir);
}

TEST(cli_args, StagedOutputsLeaveNothingWhenTheCommandFails) {
  const fs::path dir = temp_dir("fail");
  write_file(dir / "results.json", "old");
  fs::create_directories(dir / "kept");
  try {
    StagedOutputs out;
    out.create_folder(dir / "kept");           // existed: stays
    out.create_folder(dir / "new" / "inner");  // created: removed
    write_file(out.staged(dir / "results.json"), "half");
    write_file(out.staged(dir / "new" / "inner" / "a.csv"), "half");
    write_file(out.staged(dir / "kept" / "b.csv"), "half");
    throw std::runtime_error("the command fails");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read_file(dir / "results.json"), "old");
  EXPECT_FALSE(fs::exists(dir / "new"));
  EXPECT_TRUE(fs::is_directory(dir / "kept"));
  EXPECT_TRUE(fs::is_empty(dir / "kept"));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 2u);  // results.json and kept
  fs::remove_all(dir);
}
