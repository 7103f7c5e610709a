// Command-line options of the benchmark programs: "--name value" pairs and comma lists.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace arbor {

/// Calls `set(name, value)` for each "--name value" pair of argv; `set` returns false for a
/// name it does not know. --help or -h prints `usage` to stdout and exits 0; an unknown name
/// or a name without its value prints the reason and `usage` to stderr and exits 2, so that
/// a mistyped or lone option never starts a long benchmark with the defaults.
template <class Set>
void parse_bench_options(int argc, char** argv, const char* program, const char* usage, Set set) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("usage: %s\n", usage);
      std::exit(0);
    }
    std::string why;
    if (i + 1 >= argc)
      why = a + " needs a value";
    else if (!set(a, std::string(argv[i + 1])))
      why = "unknown option " + a;
    if (!why.empty()) {
      std::fprintf(stderr, "%s: %s\nusage: %s\n", program, why.c_str(), usage);
      std::exit(2);
    }
    ++i;
  }
}

/// The non-empty items of a list separated by `sep` (default: comma).
inline std::vector<std::string> split_list(const std::string& s, char sep = ',') {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, sep);)
    if (!x.empty()) out.push_back(x);
  return out;
}

/// The items of a comma-separated list of integers (std::stoi; throws on a non-number).
inline std::vector<int> split_ints(const std::string& s) {
  std::vector<int> out;
  for (const std::string& x : split_list(s)) out.push_back(std::stoi(x));
  return out;
}

}  // namespace arbor
