#include "workflows/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/errors.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace arbor {
namespace {

const json kNull = nullptr;

// The resolved configuration goes into JSON (report.json), which holds UTF-8 only.
bool is_utf8(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    int n = 0;
    uint32_t cp = 0;
    if (c < 0x80)
      n = 0, cp = c;
    else if ((c & 0xE0) == 0xC0)
      n = 1, cp = c & 0x1F;
    else if ((c & 0xF0) == 0xE0)
      n = 2, cp = c & 0x0F;
    else if ((c & 0xF8) == 0xF0)
      n = 3, cp = c & 0x07;
    else
      return false;
    for (int k = 1; k <= n; ++k) {
      if (i + k >= s.size()) return false;
      const unsigned char d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    // Overlong forms, surrogates and values above U+10FFFF are not UTF-8.
    if ((n == 1 && cp < 0x80) || (n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) ||
        cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
      return false;
    i += n + 1;
  }
  return true;
}

}  // namespace

const std::vector<KeySpec>& workflow_schema() {
  static const std::vector<KeySpec> schema = [] {
    // The workflow's own keys (no stage parameter, no CLI option of a stage command).
    auto key = [](std::string path, KeyType type, json fallback, std::string doc) {
      KeySpec k;
      k.path = std::move(path);
      k.type = type;
      k.fallback = std::move(fallback);
      k.doc = std::move(doc);
      return k;
    };
    const std::vector<KeySpec> own = {
        key("input", KeyType::path, "",
            "image file (.nii, .nii.gz, .nrrd, .mha, .mhd) or DICOM folder"),
        key("output_dir", KeyType::path, "",
            "folder for every output (default: <workflow name>-out beside the file)"),
        key("segmentation.input", KeyType::path, "",
            "start from this mask instead of segmenting `input`"),
        key("surface.input", KeyType::path, "",
            "start from this surface file (skips segmentation and extraction)"),
        key("outlets.enabled", KeyType::boolean, true,
            "find, cut and cap the outlets (false: stop after the surface)"),
        key("volume.enabled", KeyType::boolean, true,
            "make the tetrahedral mesh (false: stop after the outlets)"),
    };
    auto section_of = [](const std::string& path) {
      const size_t dot = path.find('.');
      return dot == std::string::npos ? std::string() : path.substr(0, dot);
    };
    std::vector<KeySpec> keys;
    for (const std::string section : {"", "segmentation", "surface", "outlets", "volume"}) {
      for (const KeySpec& k : own)
        if (section_of(k.path) == section) keys.push_back(k);
      for (const Param& p : parameter_registry())
        if (section_of(p.spec.path) == section) keys.push_back(p.spec);
    }
    return keys;
  }();
  return schema;
}

std::string did_you_mean(const std::string& key, const std::vector<std::string>& candidates) {
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (size_t j = 1; j <= b.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
      std::swap(prev, cur);
    }
    return prev[b.size()];
  };
  std::string best;
  size_t best_d = std::max<size_t>(2, key.size() / 3) + 1;  // accept up to max(2, n/3) edits
  for (const auto& c : candidates) {
    const size_t d = distance(key, c);
    if (d < best_d || (d == best_d && !best.empty() && c < best)) best_d = d, best = c;
  }
  return best;
}

namespace {

struct Leaf {
  YAML::Node node;
  std::string where;
};

class Loader {
 public:
  Loader(std::string name, std::string base_dir)
      : name_(std::move(name)), base_(std::move(base_dir)) {}

  // One CLI option's value: messages name the option only ("--x: value 1 is out of range …").
  json option_value(const KeySpec& k, const YAML::Node& value, const std::string& option) {
    cli_ = true;
    const json v = convert(k, {value, option});
    finish();
    return v;
  }

  json run(YAML::Node root, const std::vector<std::string>& overrides) {
    if (!root.IsNull() && !root.IsMap()) {
      fail(where(root), "", "the workflow must be a mapping of keys (input:, output_dir:, …)");
      finish();
    }
    for (const auto& o : overrides) apply_override(root, o);
    if (root.IsMap()) walk(root, "");
    json out = json::object();
    for (const KeySpec& k : workflow_schema()) {
      json value = k.fallback;
      auto it = leaves_.find(k.path);
      if (it != leaves_.end()) value = convert(k, it->second);
      if (k.type == KeyType::path && value.is_string()) value = resolve(value.get<std::string>());
      out[json::json_pointer("/" + slashes(k.path))] = value;
    }
    cross_checks(out);
    finish();
    return out;
  }

 private:
  static std::string slashes(std::string p) {
    std::replace(p.begin(), p.end(), '.', '/');
    return p;
  }

  std::string where(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    return m.line >= 0 ? name_ + ":" + std::to_string(m.line + 1) : "--set";
  }

  // One line per problem: keys and values quoted from the file may hold line breaks or
  // other control characters (a quoted YAML key "a\nb"), shown as '?'.
  void fail(const std::string& at, const std::string& key, const std::string& what) {
    std::string line = at + ": " + (key.empty() ? "" : key + ": ") + what;
    for (char& c : line)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) c = '?';
    errors_.push_back(line);
  }

  void finish() {
    if (errors_.empty()) return;
    std::string msg;
    for (size_t i = 0; i < errors_.size(); ++i) msg += (i ? "\n" : "") + errors_[i];
    throw InvalidInput(msg);
  }

  static bool is_section(const std::string& path) {
    for (const KeySpec& k : workflow_schema())
      if (k.path.rfind(path + ".", 0) == 0) return true;
    return false;
  }
  static const KeySpec* find_key(const std::string& path) {
    for (const KeySpec& k : workflow_schema())
      if (k.path == path) return &k;
    return nullptr;
  }
  // Names valid directly under `prefix` ("" = top level).
  static std::vector<std::string> children(const std::string& prefix) {
    std::vector<std::string> out;
    for (const KeySpec& k : workflow_schema()) {
      if (!prefix.empty() && k.path.rfind(prefix + ".", 0) != 0) continue;
      const std::string rest = prefix.empty() ? k.path : k.path.substr(prefix.size() + 1);
      const std::string first = rest.substr(0, rest.find('.'));
      if (std::find(out.begin(), out.end(), first) == out.end()) out.push_back(first);
    }
    return out;
  }

  void walk(const YAML::Node& map, const std::string& prefix) {
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) {
        fail(where(it->first), prefix, "a key must be a plain name, got " + text_of(it->first));
        continue;
      }
      const std::string key = it->first.Scalar();
      const std::string path = prefix.empty() ? key : prefix + "." + key;
      const std::string at = where(it->first);
      if (find_key(path)) {
        leaves_[path] = {it->second, at};
      } else if (is_section(path)) {
        if (it->second.IsMap())
          walk(it->second, path);
        else if (!it->second.IsNull())
          fail(at, path, "expected a mapping of keys (" + join(children(path)) + ")");
      } else {
        const std::string guess = did_you_mean(key, children(prefix));
        fail(at, path,
             "unknown key" + (guess.empty()
                                  ? std::string()
                                  : " (did you mean '" +
                                        (prefix.empty() ? guess : prefix + "." + guess) + "'?)"));
      }
    }
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
    return s;
  }

  static std::string text_of(const YAML::Node& n) {
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }

  json convert(const KeySpec& k, const Leaf& leaf) {
    const YAML::Node& n = leaf.node;
    const std::string& at = leaf.where;
    // A finite number (YAML's .nan and .inf are refused: no parameter means them).
    auto number = [&](const YAML::Node& x, double& out) {
      if (!x.IsScalar()) return false;
      try {
        out = x.as<double>();
        return std::isfinite(out);
      } catch (const YAML::Exception&) {
        return false;
      }
    };
    auto in_range = [&](double v) {
      if (!k.range.contains(v)) {
        std::ostringstream os;
        os << "value " << v << " is out of range " << k.range.text();
        fail(at, label(k), os.str());
        return false;
      }
      return true;
    };
    if (n.IsNull() && k.fallback.is_null()) return nullptr;  // optional, explicitly unset
    switch (k.type) {
      case KeyType::string:
      case KeyType::path: {
        if (!n.IsScalar())
          return fail(at, label(k), "expected a text value, got " + text_of(n)), k.fallback;
        const std::string s = n.Scalar();
        if (!is_utf8(s)) return fail(at, label(k), "the text is not valid UTF-8"), k.fallback;
        if (!k.choices.empty() &&
            std::find(k.choices.begin(), k.choices.end(), s) == k.choices.end()) {
          const std::string guess = did_you_mean(s, k.choices);
          fail(at, label(k),
               "'" + s + "' is not one of " + join(k.choices) +
                   (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
          return k.fallback;
        }
        return s;
      }
      case KeyType::boolean:
        try {
          if (n.IsScalar()) return n.as<bool>();
        } catch (const YAML::Exception&) {
        }
        fail(at, label(k), "expected true or false, got " + text_of(n));
        return k.fallback;
      case KeyType::integer: {
        double v = 0;
        // Whole and within ±2^53 before the conversion (converting a larger double is UB).
        if (!number(n, v) || std::abs(v) > 9007199254740992.0 || v != std::floor(v)) {
          fail(at, label(k), "expected a whole number, got " + text_of(n));
          return k.fallback;
        }
        return in_range(v) ? json(static_cast<long long>(v)) : k.fallback;
      }
      case KeyType::number: {
        double v = 0;
        if (!number(n, v))
          return fail(at, label(k), "expected a finite number, got " + text_of(n)), k.fallback;
        return in_range(v) ? json(v) : k.fallback;
      }
      case KeyType::point:
      case KeyType::point_list: {
        auto point = [&](const YAML::Node& p, json& out) {
          if (!p.IsSequence() || p.size() != 3) return false;
          out = json::array();
          for (const auto& c : p) {
            double v = 0;
            if (!number(c, v)) return false;
            out.push_back(v);
          }
          return true;
        };
        json out;
        if (k.type == KeyType::point) {
          if (!point(n, out))
            return fail(at, label(k), "expected a point [x, y, z], got " + text_of(n)), k.fallback;
          return out;
        }
        if (!n.IsSequence())
          return fail(at, label(k), "expected a list of points [[x, y, z], …]"), k.fallback;
        json list = json::array();
        for (const auto& p : n) {
          if (!point(p, out))
            return fail(at, label(k), "expected a list of points [[x, y, z], …]"), k.fallback;
          list.push_back(out);
        }
        return list;
      }
      case KeyType::string_list: {
        json list = json::array();
        const YAML::Node items = n;
        if (!items.IsSequence())
          return fail(at, label(k), "expected a list, got " + text_of(n)), k.fallback;
        for (const auto& s : items) {
          if (!s.IsScalar()) return fail(at, label(k), "expected a list of names"), k.fallback;
          if (!is_utf8(s.Scalar()))
            return fail(at, label(k), "the text is not valid UTF-8"), k.fallback;
          if (!k.choices.empty() &&
              std::find(k.choices.begin(), k.choices.end(), s.Scalar()) == k.choices.end()) {
            const std::string guess = did_you_mean(s.Scalar(), k.choices);
            fail(at, label(k),
                 "'" + s.Scalar() + "' is not one of " + join(k.choices) +
                     (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
            return k.fallback;
          }
          list.push_back(s.Scalar());
        }
        return list;
      }
    }
    return k.fallback;
  }

  std::string resolve(const std::string& p) const {
    if (p.empty() || fs::path(p).is_absolute()) return p;
    return (fs::path(base_) / p).lexically_normal().string();
  }

  void apply_override(YAML::Node& root, const std::string& text) {
    const size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0) {
      fail("--set", "", "'" + text + "' is not key.path=value");
      return;
    }
    const std::string path = text.substr(0, eq);
    YAML::Node value;
    try {
      value = YAML::Load(text.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      fail("--set", path, "cannot parse the value: " + e.msg);
      return;
    }
    if (!find_key(path)) {
      std::vector<std::string> all;
      for (const KeySpec& k : workflow_schema()) all.push_back(k.path);
      const std::string guess = did_you_mean(path, all);
      fail("--set", path,
           "unknown key" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
      return;
    }
    if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
    std::vector<std::string> parts;
    std::stringstream ss(path);
    for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
    set_path(root, parts, 0, value);
  }

  static void set_path(YAML::Node node, const std::vector<std::string>& parts, size_t i,
                       const YAML::Node& value) {
    if (i + 1 == parts.size()) {
      node[parts[i]] = value;
      return;
    }
    YAML::Node child = node[parts[i]];
    if (!child.IsMap()) child = YAML::Node(YAML::NodeType::Map);
    set_path(child, parts, i + 1, value);
  }

  void cross_checks(const json& cfg) {
    const std::string input = cfg["input"], seg_in = cfg["segmentation"]["input"],
                      surf_in = cfg["surface"]["input"];
    auto exists = [&](const std::string& key, const std::string& p) {
      std::error_code ec;
      if (!p.empty() && !fs::exists(p, ec)) {
        auto it = leaves_.find(key);
        fail(it != leaves_.end() ? it->second.where : name_, key, p + ": no such file or folder");
      }
    };
    if (input.empty() && seg_in.empty() && surf_in.empty())
      fail(name_, "input",
           "missing: give input (an image), segmentation.input (a mask) or surface.input (a "
           "surface)");
    if (surf_in.empty() && seg_in.empty()) exists("input", input);
    if (surf_in.empty()) exists("segmentation.input", seg_in);
    exists("surface.input", surf_in);
    const json& lo = cfg["segmentation"]["lower"];
    const json& up = cfg["segmentation"]["upper"];
    if (lo.is_number() && up.is_number() && lo.get<double>() > up.get<double>())
      fail(leaves_.count("segmentation.lower") ? leaves_["segmentation.lower"].where : name_,
           "segmentation.lower", "lower threshold is above segmentation.upper");
  }

  std::string label(const KeySpec& k) const { return cli_ ? std::string() : k.path; }

  std::string name_, base_;
  bool cli_ = false;
  std::map<std::string, Leaf> leaves_;
  std::vector<std::string> errors_;
};

}  // namespace

nlohmann::json load_workflow_text(const std::string& yaml_text, const std::string& base_dir,
                                  const std::string& name,
                                  const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InvalidInput(name + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  Loader loader(name, base_dir);
  json cfg = loader.run(root, overrides);
  return cfg;
}

nlohmann::json load_workflow(const std::string& yaml_path,
                             const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (!fs::is_regular_file(yaml_path, ec)) throw IoError(yaml_path + ": no such workflow file");
  std::ifstream in(yaml_path);
  if (!in) throw IoError(yaml_path + ": cannot read");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const fs::path p = fs::absolute(yaml_path);
  json cfg = load_workflow_text(text, p.parent_path().string(), yaml_path, overrides);
  if (cfg["output_dir"].get<std::string>().empty())
    cfg["output_dir"] = (p.parent_path() / (p.stem().string() + "-out")).string();
  return cfg;
}

nlohmann::json parse_option_value(const KeySpec& spec, const std::string& text,
                                  const std::string& option) {
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception&) {
    value = YAML::Node(text);  // not YAML: the text itself (refused below unless a string)
  }
  if (!value.IsScalar()) value = YAML::Node(text);
  Loader loader(option, "");
  return loader.option_value(spec, value, option);
}

std::string workflow_keys_help() {
  std::ostringstream os;
  os << "Workflow keys (YAML; paths relative to the file):\n";
  for (const KeySpec& k : workflow_schema()) {
    os << "  " << k.path << " = "
       << (k.fallback.is_null() ? std::string("(unset)") : k.fallback.dump())
       << (k.unit.empty() || !k.fallback.is_number() ? "" : " " + k.unit) << "  — " << k.doc
       << (k.unit.empty() || k.fallback.is_number()
               ? ""
               : " (" + k.unit + ")");  // "(unset) mm" reads badly
    if (!k.choices.empty())
      os << " [" << [&] {
        std::string s;
        for (size_t i = 0; i < k.choices.size(); ++i) s += (i ? "|" : "") + k.choices[i];
        return s;
      }() << "]";
    if ((k.type == KeyType::number || k.type == KeyType::integer) && k.range.bounded())
      os << "; range " << k.range.text();
    os << "\n";
  }
  return os.str();
}

}  // namespace arbor
