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
    if (c < 0x80) n = 0, cp = c;
    else if ((c & 0xE0) == 0xC0) n = 1, cp = c & 0x1F;
    else if ((c & 0xF0) == 0xE0) n = 2, cp = c & 0x0F;
    else if ((c & 0xF8) == 0xF0) n = 3, cp = c & 0x07;
    else return false;
    for (int k = 1; k <= n; ++k) {
      if (i + k >= s.size()) return false;
      const unsigned char d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    // Overlong forms, surrogates and values above U+10FFFF are not UTF-8.
    if ((n == 1 && cp < 0x80) || (n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) || cp > 0x10FFFF ||
        (cp >= 0xD800 && cp <= 0xDFFF))
      return false;
    i += n + 1;
  }
  return true;
}

}  // namespace

const std::vector<KeySpec>& workflow_schema() {
  using K = KeyType;
  static const std::vector<KeySpec> schema = {
      {"input", K::path, "", "image file (.nii, .nii.gz, .nrrd, .mha, .mhd) or DICOM folder"},
      {"series_uid", K::string, "", "DICOM series to read (default: the one with most slices)"},
      {"output_dir", K::path, "", "folder for every output (default: <workflow name>-out beside the file)"},
      {"segmentation.input", K::path, "", "start from this mask instead of segmenting `input`"},
      {"segmentation.lower", K::number, kNull, "lower threshold (inclusive); Otsu when no bound is given"},
      {"segmentation.upper", K::number, kNull, "upper threshold (inclusive)"},
      {"segmentation.seeds", K::point_list, json::array(), "keep the region connected to these physical points"},
      {"segmentation.largest_component", K::boolean, true, "keep the largest connected component"},
      {"segmentation.fill_holes", K::boolean, true, "fill cavities not connected to the border"},
      {"surface.input", K::path, "", "start from this surface file (skips segmentation and extraction)"},
      {"surface.largest_component", K::boolean, true, "keep the largest surface component"},
      {"surface.smoothing.method", K::string, "volume_conserving", "smoothing method",
       -1e300, 1e300, {"volume_conserving", "windowed_sinc", "none"}},
      {"surface.smoothing.iterations", K::integer, 20, "smoothing sweeps", 0, 10000},
      {"surface.smoothing.relaxation", K::number, 0.5, "smoothing step factor", 1e-6, 1.0},
      {"surface.smoothing.passband", K::number, 0.1, "windowed_sinc pass band", 1e-4, 2.0},
      {"surface.frame", K::string, "lps", "frame of every output coordinate: lps (ITK, as read) or ras (x and y negated)",
       -1e300, 1e300, {"lps", "ras"}},
      {"outlets.enabled", K::boolean, true, "find, cut and cap the outlets (false: stop after the surface)"},
      {"outlets.tips_only", K::boolean, false, "identify and report the tips without cutting (stops there)"},
      {"outlets.inlet", K::point, kNull, "the outlet nearest this point is the inlet (default: the largest)"},
      {"outlets.min_radius", K::number, 0.0, "smallest tip radius in mm (0: only the edge-length bound)", 0, 1e6},
      {"outlets.growth_factor", K::number, 1.1, "sphere enlargement per growth step", 1.0, 2.0},
      {"outlets.orthogonality_deg", K::number, 50.0, "minimum angle between a cut plane and the surface", 0, 90},
      {"outlets.rho_max", K::number, 0.6, "largest sigma3/sigma2 of a tube-like cut", 0, 1},
      {"outlets.max_iterations", K::integer, 40, "sphere-growth iterations per seed", 1, 1000},
      {"outlets.seed_curvature_ratio", K::number, 0.15, "a seed needs kappa2 <= ratio * kappa1 (0: every doubly convex vertex)", 0, 1},
      {"outlets.detect_flat_ends", K::boolean, true, "also take planar (image-border) ends as tips"},
      {"volume.enabled", K::boolean, true, "make the tetrahedral mesh (false: stop after the outlets)"},
      {"volume.edge_length", K::number, 0.0, "uniform target edge length in mm (0: sized from the local vessel radius)", 0, 1e6},
      {"volume.cells_per_radius", K::number, 4.0, "edges per local vessel radius: h = r / cells_per_radius", 0.1, 100},
      {"volume.min_edge", K::number, 0.0, "smallest radius-sized edge length in mm (0: no bound)", 0, 1e6},
      {"volume.max_edge", K::number, 0.0, "largest radius-sized edge length in mm (0: no bound)", 0, 1e6},
      {"volume.remesh", K::boolean, true, "remesh the wall to the size before TetGen (caps kept as they are)"},
      {"volume.max_tets", K::number, 20e6, "warn before meshing when more tets than this are expected", 1, 1e12},
      {"volume.radius_edge", K::number, 1.4, "TetGen radius-edge bound", 1.0, 10.0},
      {"volume.min_dihedral", K::number, 10.0, "TetGen dihedral target in degrees", 0, 20},
      {"volume.preserve_surface", K::boolean, true, "keep the surface triangulation (TetGen -Y)"},
      {"volume.formats", K::string_list, json::array({"vtu", "msh", "simvascular"}), "volume mesh formats",
       -1e300, 1e300, {"vtu", "msh", "simvascular", "openfoam"}},
      {"threads", K::integer, 0, "threads for the parallel stages (0: all cores)", 0, 1024},
  };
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
  Loader(std::string name, std::string base_dir) : name_(std::move(name)), base_(std::move(base_dir)) {}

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
        fail(at, path, "unknown key" + (guess.empty() ? std::string() : " (did you mean '" +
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
      if (v < k.min || v > k.max) {
        std::ostringstream os;
        os << "value " << v << " is out of range [" << k.min << ", " << k.max << "]";
        fail(at, k.path, os.str());
        return false;
      }
      return true;
    };
    if (n.IsNull() && k.fallback.is_null()) return nullptr;  // optional, explicitly unset
    switch (k.type) {
      case KeyType::string:
      case KeyType::path: {
        if (!n.IsScalar()) return fail(at, k.path, "expected a text value, got " + text_of(n)), k.fallback;
        const std::string s = n.Scalar();
        if (!is_utf8(s)) return fail(at, k.path, "the text is not valid UTF-8"), k.fallback;
        if (!k.choices.empty() && std::find(k.choices.begin(), k.choices.end(), s) == k.choices.end()) {
          const std::string guess = did_you_mean(s, k.choices);
          fail(at, k.path, "'" + s + "' is not one of " + join(k.choices) +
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
        fail(at, k.path, "expected true or false, got " + text_of(n));
        return k.fallback;
      case KeyType::integer: {
        double v = 0;
        // Whole and within ±2^53 before the conversion (converting a larger double is UB).
        if (!number(n, v) || std::abs(v) > 9007199254740992.0 || v != std::floor(v)) {
          fail(at, k.path, "expected a whole number, got " + text_of(n));
          return k.fallback;
        }
        return in_range(v) ? json(static_cast<long long>(v)) : k.fallback;
      }
      case KeyType::number: {
        double v = 0;
        if (!number(n, v)) return fail(at, k.path, "expected a finite number, got " + text_of(n)), k.fallback;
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
          if (!point(n, out)) return fail(at, k.path, "expected a point [x, y, z], got " + text_of(n)), k.fallback;
          return out;
        }
        if (!n.IsSequence()) return fail(at, k.path, "expected a list of points [[x, y, z], …]"), k.fallback;
        json list = json::array();
        for (const auto& p : n) {
          if (!point(p, out)) return fail(at, k.path, "expected a list of points [[x, y, z], …]"), k.fallback;
          list.push_back(out);
        }
        return list;
      }
      case KeyType::string_list: {
        json list = json::array();
        const YAML::Node items = n;
        if (!items.IsSequence()) return fail(at, k.path, "expected a list, got " + text_of(n)), k.fallback;
        for (const auto& s : items) {
          if (!s.IsScalar()) return fail(at, k.path, "expected a list of names"), k.fallback;
          if (!is_utf8(s.Scalar())) return fail(at, k.path, "the text is not valid UTF-8"), k.fallback;
          if (!k.choices.empty() &&
              std::find(k.choices.begin(), k.choices.end(), s.Scalar()) == k.choices.end()) {
            const std::string guess = did_you_mean(s.Scalar(), k.choices);
            fail(at, k.path, "'" + s.Scalar() + "' is not one of " + join(k.choices) +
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
      fail("--set", path, "unknown key" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
      return;
    }
    if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
    std::vector<std::string> parts;
    std::stringstream ss(path);
    for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
    set_path(root, parts, 0, value);
  }

  static void set_path(YAML::Node node, const std::vector<std::string>& parts, size_t i, const YAML::Node& value) {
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
      fail(name_, "input", "missing: give input (an image), segmentation.input (a mask) or surface.input (a surface)");
    if (surf_in.empty() && seg_in.empty()) exists("input", input);
    if (surf_in.empty()) exists("segmentation.input", seg_in);
    exists("surface.input", surf_in);
    const json& lo = cfg["segmentation"]["lower"];
    const json& up = cfg["segmentation"]["upper"];
    if (lo.is_number() && up.is_number() && lo.get<double>() > up.get<double>())
      fail(leaves_.count("segmentation.lower") ? leaves_["segmentation.lower"].where : name_,
           "segmentation.lower", "lower threshold is above segmentation.upper");
  }

  std::string name_, base_;
  std::map<std::string, Leaf> leaves_;
  std::vector<std::string> errors_;
};

}  // namespace

nlohmann::json load_workflow_text(const std::string& yaml_text, const std::string& base_dir,
                                  const std::string& name, const std::vector<std::string>& overrides) {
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

nlohmann::json load_workflow(const std::string& yaml_path, const std::vector<std::string>& overrides) {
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

std::string workflow_keys_help() {
  std::ostringstream os;
  os << "Workflow keys (YAML; paths relative to the file):\n";
  for (const KeySpec& k : workflow_schema()) {
    os << "  " << k.path << " = " << (k.fallback.is_null() ? std::string("(unset)") : k.fallback.dump())
       << "  — " << k.doc;
    if (!k.choices.empty()) os << " [" << [&] {
        std::string s;
        for (size_t i = 0; i < k.choices.size(); ++i) s += (i ? "|" : "") + k.choices[i];
        return s;
      }() << "]";
    os << "\n";
  }
  return os.str();
}

}  // namespace arbor
