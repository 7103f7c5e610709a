#include "bench/bench_options.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

using namespace arbor;

namespace {

// Runs parse_bench_options on `args` (argv[0] added) with a setter that knows --sizes and
// --runs; returns the pairs it was handed, in order.
std::vector<std::pair<std::string, std::string>> parse(std::vector<std::string> args) {
  args.insert(args.begin(), "bench");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  std::vector<std::pair<std::string, std::string>> seen;
  parse_bench_options(static_cast<int>(argv.size()), argv.data(), "bench",
                      "bench [--sizes A,B] [--runs N]",
                      [&](const std::string& a, const std::string& v) {
                        if (a != "--sizes" && a != "--runs") return false;
                        seen.emplace_back(a, v);
                        return true;
                      });
  return seen;
}

}  // namespace

TEST(BenchOptions, PairsAreHandedOnInOrder) {
  const auto seen = parse({"--runs", "3", "--sizes", "1M,3M"});
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0], std::make_pair(std::string("--runs"), std::string("3")));
  EXPECT_EQ(seen[1], std::make_pair(std::string("--sizes"), std::string("1M,3M")));
  EXPECT_TRUE(parse({}).empty());
}

// A lone --help (argc 2) used to fall through the pair loop and start the whole benchmark.
TEST(BenchOptions, HelpPrintsTheUsageAndExitsZero) {
  EXPECT_EXIT(parse({"--help"}), testing::ExitedWithCode(0), "");
  EXPECT_EXIT(parse({"--runs", "3", "-h"}), testing::ExitedWithCode(0), "");
}

TEST(BenchOptions, LoneOrUnknownOptionExitsTwoNamingIt) {
  EXPECT_EXIT(parse({"--sizes"}), testing::ExitedWithCode(2), "bench: --sizes needs a value");
  EXPECT_EXIT(parse({"--threads", "2"}), testing::ExitedWithCode(2),
              "bench: unknown option --threads");
  EXPECT_EXIT(parse({"--runs", "3", "--sizes"}), testing::ExitedWithCode(2),
              "--sizes needs a value");
}

TEST(BenchOptions, ListsDropEmptyItems) {
  EXPECT_EQ(split_list("100k,,1M,"), (std::vector<std::string>{"100k", "1M"}));
  EXPECT_EQ(split_ints("256,512"), (std::vector<int>{256, 512}));
  EXPECT_TRUE(split_list("").empty());
  EXPECT_EQ(split_list("4.45:0.5::12", ':'), (std::vector<std::string>{"4.45", "0.5", "12"}));
  EXPECT_THROW(split_ints("256,x"), std::invalid_argument);
}
