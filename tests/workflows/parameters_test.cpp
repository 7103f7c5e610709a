// The parameter registry (workflows/parameters.h): every entry reaches the YAML schema and
// loader, the runner's mapping, its command's CLI options, both helps and report.json.
// Each entry is given a value other than its default and followed through each surface.
#include "workflows/parameters.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "workflows/cli.h"
#include "workflows/config.h"
#include "workflows/runner.h"

namespace fs = std::filesystem;
using namespace arbor;
using nlohmann::json;

namespace {

fs::path dir(const std::string& name) {
  const fs::path d = fs::path(ARBOR_TEST_TMP) / "parameters" / name;
  fs::create_directories(d);
  std::ofstream(d / "scan.nii.gz") << "x";
  std::ofstream(d / "surface.vtp") << "x";
  return d;
}

json::json_pointer pointer(const std::string& dotted) {
  std::string s = "/" + dotted;
  for (char& c : s)
    if (c == '.') c = '/';
  return json::json_pointer(s);
}

// A valid value of `k` that is not its default.
json other_value(const KeySpec& k) {
  const json& d = k.fallback;
  switch (k.type) {
    case KeyType::boolean:
      return !d.get<bool>();
    case KeyType::integer:
    case KeyType::number: {
      if (d.is_null()) return 7.5;
      const double v = d.get<double>();
      const double lo = std::isfinite(k.range.min) ? k.range.min : v - 2;
      const double hi = std::isfinite(k.range.max) ? k.range.max : v + 2;
      std::vector<double> tries = {v + 1, v - 1, (v + hi) / 2, (v + lo) / 2};
      for (double t : tries) {
        if (k.type == KeyType::integer) t = std::round(t);
        if (t != v && k.range.contains(t))
          return k.type == KeyType::integer ? json(static_cast<long long>(t)) : json(t);
      }
      ADD_FAILURE() << k.path << ": no other value in " << k.range.text();
      return d;
    }
    case KeyType::string:
    case KeyType::path:
      for (const std::string& c : k.choices)
        if (c != d) return c;
      return "1.2.840.99";
    case KeyType::point:
      return json::array({1.5, 2.0, 3.25});
    case KeyType::point_list:
      return json::array({json::array({1.5, 2.0, 3.25}), json::array({4.0, 5.0, 6.0})});
    case KeyType::string_list: {
      const json last = json::array({k.choices.back()});
      return last != d ? last : json::array({k.choices.front()});
    }
  }
  return d;
}

// "a.b.c" = v as nested YAML flow mappings: "a: {b: {c: v}}".
std::string yaml_of(const std::string& path, const json& v) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  std::string text = v.dump();
  for (size_t i = parts.size(); i-- > 1;) text = "{" + parts[i] + ": " + text + "}";
  return parts[0] + ": " + text + "\n";
}

// The command line that sets `p` to `v` through the option spelled `name`.
std::vector<std::string> command_line(const Param& p, const json& v, const std::string& name) {
  std::vector<std::string> args = {"arbormesh", stage_command(p.stage), "in.file", "-o",
                                   "out.file"};
  auto point = [](const json& x) {
    std::ostringstream os;
    os << x[0].get<double>() << "," << x[1].get<double>() << "," << x[2].get<double>();
    return os.str();
  };
  switch (p.spec.type) {
    case KeyType::boolean:
      args.push_back(name);
      break;
    case KeyType::point:
      args.insert(args.end(), {name, point(v)});
      break;
    case KeyType::point_list:
      for (const auto& x : v) args.insert(args.end(), {name, point(x)});
      break;
    case KeyType::string_list: {
      std::string csv;
      for (const auto& s : v) csv += (csv.empty() ? "" : ",") + s.get<std::string>();
      args.insert(args.end(), {name, csv});
      break;
    }
    case KeyType::string:
    case KeyType::path:
      args.insert(args.end(), {name, v.get<std::string>()});
      break;
    default:
      args.insert(args.end(), {name, v.dump()});
  }
  return args;
}

// Every other entry still holds its default (no two entries share a field).
void expect_others_default(const StageConfigs& c, const Param& set, const std::string& how) {
  for (const Param& q : parameter_registry())
    if (&q != &set)
      EXPECT_EQ(q.get(c), q.spec.fallback)
          << how << " " << set.spec.path << " also changed " << q.spec.path;
}

}  // namespace

TEST(ParameterRegistry, CoversTheStageParametersOnce) {
  const auto& reg = parameter_registry();
  ASSERT_EQ(reg.size(), 87u);  // the entries of parameters.cpp; update with the table
  std::set<std::string> keys;
  for (const Param& p : reg) {
    EXPECT_TRUE(keys.insert(p.spec.path).second) << p.spec.path << " twice";
    EXPECT_FALSE(p.spec.doc.empty()) << p.spec.path;
    EXPECT_EQ(p.cli_names.at(0), cli_option_name(p.spec));
    EXPECT_EQ(find_param(p.spec.path), &p);
    // The default is the struct's and lies in the range.
    EXPECT_EQ(p.get(StageConfigs{}), p.spec.fallback) << p.spec.path;
    if (p.spec.fallback.is_number())
      EXPECT_TRUE(p.spec.range.contains(p.spec.fallback.get<double>())) << p.spec.path;
  }
  // The figures the issue names: growth_factor = 1 is refused, min_dihedral reaches 30.
  EXPECT_FALSE(find_param("outlets.growth_factor")->spec.range.contains(1.0));
  EXPECT_TRUE(find_param("volume.min_dihedral")->spec.range.contains(30.0));
  EXPECT_EQ(cli_option_name(find_param("volume.remesh")->spec), "--no-remesh");
  EXPECT_EQ(cli_option_name(find_param("surface.smoothing.iterations")->spec),
            "--smoothing-iterations");
}

TEST(ParameterRegistry, EveryEntryIsAWorkflowKeyTheRunnerMaps) {
  const fs::path d = dir("yaml");
  for (const Param& p : parameter_registry()) {
    int in_schema = 0;
    for (const KeySpec& k : workflow_schema()) in_schema += k.path == p.spec.path;
    EXPECT_EQ(in_schema, 1) << p.spec.path;

    // Unset: the default. Set in the file: the value, into the field the runner fills.
    const json defaults = load_workflow_text("input: scan.nii.gz\n", d.string(), "wf.yaml");
    EXPECT_EQ(defaults.at(pointer(p.spec.path)), p.spec.fallback) << p.spec.path;
    const json v = other_value(p.spec);
    const std::string yaml = "input: scan.nii.gz\n" + yaml_of(p.spec.path, v);
    json cfg;
    try {
      cfg = load_workflow_text(yaml, d.string(), "wf.yaml");
    } catch (const std::exception& e) {
      ADD_FAILURE() << yaml << e.what();
      continue;
    }
    EXPECT_EQ(cfg.at(pointer(p.spec.path)), v) << yaml;
    StageConfigs c;
    apply_parameters(cfg, c);
    EXPECT_EQ(p.get(c), v) << yaml;
    expect_others_default(c, p, "the YAML key");
  }
}

TEST(ParameterRegistry, EveryEntryIsAnOptionOfItsCommand) {
  for (const Param& p : parameter_registry()) {
    const json v = other_value(p.spec);
    for (const std::string& name : p.cli_names) {
      const std::vector<std::string> args = command_line(p, v, name);
      std::vector<const char*> argv;
      for (const auto& a : args) argv.push_back(a.c_str());
      CliRequest r;
      ASSERT_EQ(parse_command_line(static_cast<int>(argv.size()), argv.data(), r), -1) << name;
      EXPECT_EQ(p.get(r.stages), v) << stage_command(p.stage) << " " << name;
      expect_others_default(r.stages, p, name);
    }
  }
}

TEST(ParameterRegistry, OutOfRangeOptionIsRefusedNamingTheOption) {
  const Param& p = *find_param("outlets.growth_factor");
  const char* argv[] = {"arbormesh", "outlets", "s.vtp", "-o", "c.vtp", "--growth-factor", "1"};
  CliRequest r;
  testing::internal::CaptureStderr();
  EXPECT_EQ(parse_command_line(7, argv, r), 2);
  EXPECT_EQ(testing::internal::GetCapturedStderr(),
            "arbormesh: error: --growth-factor: value 1 is out of range (1, 2]\n");
  EXPECT_EQ(p.get(r.stages), p.spec.fallback);
}

TEST(ParameterRegistry, EveryEntryIsInBothHelps) {
  const std::string keys = workflow_keys_help();
  EXPECT_NE(command_help("run").find(keys), std::string::npos);
  for (const Param& p : parameter_registry()) {
    EXPECT_NE(keys.find("\n  " + p.spec.path + " = "), std::string::npos) << p.spec.path;
    const std::string help = command_help(stage_command(p.stage));
    EXPECT_NE(help.find("YAML " + p.spec.path), std::string::npos) << p.spec.path;
    for (const std::string& name : p.cli_names) {
      const std::regex option("(^|[ ,])" + name + "([ ,=\\n]|$)");
      EXPECT_TRUE(std::regex_search(help, option))
          << stage_command(p.stage) << " --help lacks " << name;
    }
  }
}

TEST(ParameterRegistry, EveryEntryIsInTheReportsResolvedConfig) {
  // Every entry set to its other value at once; the run stops before any stage runs.
  const fs::path d = dir("report");
  std::string yaml = "surface: {input: surface.vtp}\noutlets: {enabled: false}\noutput_dir: out\n";
  std::vector<std::string> sets;
  for (const Param& p : parameter_registry())
    sets.push_back(p.spec.path + "=" + other_value(p.spec).dump());
  const json cfg = load_workflow_text(yaml, d.string(), "wf.yaml", sets);
  fs::remove_all(d / "out");
  run_workflow(cfg, RunOptions{});
  std::ifstream in(d / "out" / "report.json");
  ASSERT_TRUE(in) << "no report.json";
  const json report = json::parse(in);
  for (const Param& p : parameter_registry())
    EXPECT_EQ(report.at("config").at(pointer(p.spec.path)), other_value(p.spec)) << p.spec.path;
}
