#include "surface/ply_io.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.h"

namespace arbor {
namespace {

enum class PlyType { i8, u8, i16, u16, i32, u32, f32, f64 };

bool parse_type(const std::string& s, PlyType& t) {
  static const struct {
    const char* name;
    PlyType type;
  } table[] = {{"char", PlyType::i8},    {"int8", PlyType::i8},     {"uchar", PlyType::u8},
               {"uint8", PlyType::u8},   {"short", PlyType::i16},   {"int16", PlyType::i16},
               {"ushort", PlyType::u16}, {"uint16", PlyType::u16},  {"int", PlyType::i32},
               {"int32", PlyType::i32},  {"uint", PlyType::u32},    {"uint32", PlyType::u32},
               {"float", PlyType::f32},  {"float32", PlyType::f32}, {"double", PlyType::f64},
               {"float64", PlyType::f64}};
  for (const auto& e : table)
    if (s == e.name) {
      t = e.type;
      return true;
    }
  return false;
}

int type_size(PlyType t) {
  switch (t) {
    case PlyType::i8:
    case PlyType::u8:
      return 1;
    case PlyType::i16:
    case PlyType::u16:
      return 2;
    case PlyType::i32:
    case PlyType::u32:
    case PlyType::f32:
      return 4;
    case PlyType::f64:
      return 8;
  }
  return 0;
}

bool is_integer(PlyType t) { return t != PlyType::f32 && t != PlyType::f64; }

struct Property {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::u8;  // lists only
  PlyType type = PlyType::f32;
};

struct Element {
  std::string name;
  int64_t count = 0;
  std::vector<Property> props;
};

enum class Format { ascii, little, big };

// A header line quoted in a message: bytes other than printable ASCII shown as '?', at
// most 60 characters,
// so that the message stays one readable line whatever the file holds.
std::string printable(const std::string& s) {
  std::string out;
  for (char c : s.substr(0, 60)) {
    const unsigned char u = static_cast<unsigned char>(c);
    out += (u < 0x20 || u >= 0x7F) ? '?' : c;
  }
  return s.size() > 60 ? out + "..." : out;
}

bool host_is_little() {
  const uint16_t one = 1;
  unsigned char c;
  std::memcpy(&c, &one, 1);
  return c == 1;
}

class Reader {
 public:
  Reader(std::istream& in, Format f, const std::string& path)
      : in_(in), format_(f), path_(path), swap_((f == Format::big) == host_is_little()) {}

  double read(PlyType t) {
    if (format_ == Format::ascii) {
      // strtod rather than operator>>, which rejects "nan" and "inf" (validated later).
      if (!(in_ >> token_)) fail();
      char* end = nullptr;
      const double v = std::strtod(token_.c_str(), &end);
      if (end == token_.c_str() || *end != '\0') fail();
      return v;
    }
    unsigned char b[8];
    const int n = type_size(t);
    if (!in_.read(reinterpret_cast<char*>(b), n)) fail();
    if (swap_) std::reverse(b, b + n);
    switch (t) {
      case PlyType::i8: {
        int8_t v;
        std::memcpy(&v, b, 1);
        return v;
      }
      case PlyType::u8: {
        uint8_t v;
        std::memcpy(&v, b, 1);
        return v;
      }
      case PlyType::i16: {
        int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::u16: {
        uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::i32: {
        int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::u32: {
        uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::f32: {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::f64: {
        double v;
        std::memcpy(&v, b, 8);
        return v;
      }
    }
    return 0;
  }

  // An integer value (list count, vertex index, label): ASCII text may hold anything, so
  // the value must be whole and within int32 before it is converted.
  int64_t read_int(PlyType t) {
    const double v = read(t);
    if (!(v >= -2147483648.0 && v <= 2147483647.0) ||
        v != static_cast<double>(static_cast<int64_t>(v)))
      throw IoError(path_ + ": PLY integer value " + token_or(v) +
                    " is not a whole number within int32");
    return static_cast<int64_t>(v);
  }

  [[noreturn]] void fail() {
    throw IoError(path_ + ": PLY data ends early or holds an unreadable value");
  }

 private:
  std::istream& in_;
  Format format_;
  std::string path_;
  bool swap_;
  std::string token_;

  std::string token_or(double v) const {
    if (format_ == Format::ascii) return "\"" + token_ + "\"";
    std::ostringstream os;
    os << v;
    return os.str();
  }
};

}  // namespace

TriMesh read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the file");
  const std::string where = path + ": PLY";

  auto next_line = [&](std::string& line) {
    if (!std::getline(in, line)) throw IoError(where + " header ends before end_header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
  };
  std::string line;
  next_line(line);
  if (line != "ply") throw IoError(path + ": not a PLY file (the first line is not \"ply\")");

  Format format = Format::ascii;
  bool have_format = false;
  std::vector<Element> elements;
  for (;;) {
    next_line(line);
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "end_header") break;
    if (key == "format") {
      std::string f, version;
      ls >> f >> version;
      if (f == "ascii")
        format = Format::ascii;
      else if (f == "binary_little_endian")
        format = Format::little;
      else if (f == "binary_big_endian")
        format = Format::big;
      else
        throw IoError(where + " format \"" + printable(f) + "\" is not supported");
      have_format = true;
    } else if (key == "element") {
      Element e;
      if (!(ls >> e.name >> e.count) || e.count < 0)
        throw IoError(where + " header line \"" + printable(line) + "\" is malformed");
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) throw IoError(where + " property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        p.is_list = true;
        if (!parse_type(ct, p.count_type) || !parse_type(it, p.type) || !is_integer(p.count_type))
          throw IoError(where + " header line \"" + printable(line) + "\" has an unknown type");
      } else {
        ls >> p.name;
        if (!parse_type(t, p.type))
          throw IoError(where + " header line \"" + printable(line) + "\" has an unknown type");
      }
      if (p.name.empty())
        throw IoError(where + " header line \"" + printable(line) + "\" is malformed");
      elements.back().props.push_back(p);
    } else {
      throw IoError(where + " header line \"" + printable(line) + "\" is not understood");
    }
  }
  if (!have_format) throw IoError(where + " header has no format line");

  // Counts come from the file: bound reservations by the file size so that a corrupt
  // count fails on reading rather than on allocating.
  std::error_code ec;
  const int64_t file_size = static_cast<int64_t>(std::filesystem::file_size(path, ec));
  auto bounded = [&](int64_t n) { return static_cast<size_t>(std::min<int64_t>(n, file_size)); };

  Reader rd(in, format, path);
  TriMesh mesh;
  bool have_vertices = false;
  for (const Element& e : elements) {
    if (e.name == "vertex") {
      int ix = -1, iy = -1, iz = -1;
      for (size_t k = 0; k < e.props.size(); ++k) {
        if (e.props[k].is_list) continue;
        if (e.props[k].name == "x") ix = static_cast<int>(k);
        if (e.props[k].name == "y") iy = static_cast<int>(k);
        if (e.props[k].name == "z") iz = static_cast<int>(k);
      }
      if (ix < 0 || iy < 0 || iz < 0) throw IoError(where + " vertex element lacks x, y or z");
      mesh.points.reserve(bounded(e.count));
      for (int64_t i = 0; i < e.count; ++i) {
        Vec3 p = Vec3::Zero();
        for (size_t k = 0; k < e.props.size(); ++k) {
          const Property& pr = e.props[k];
          if (pr.is_list) {
            const int64_t n = rd.read_int(pr.count_type);
            for (int64_t j = 0; j < n; ++j) rd.read(pr.type);
            continue;
          }
          const double v = rd.read(pr.type);
          if (static_cast<int>(k) == ix) p.x() = v;
          if (static_cast<int>(k) == iy) p.y() = v;
          if (static_cast<int>(k) == iz) p.z() = v;
        }
        mesh.points.push_back(p);
      }
      have_vertices = true;
    } else if (e.name == "face") {
      int iv = -1, il = -1;
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& pr = e.props[k];
        if (pr.is_list && (pr.name == "vertex_indices" || pr.name == "vertex_index"))
          iv = static_cast<int>(k);
        if (!pr.is_list && pr.name == "CellEntityIds") {
          if (!is_integer(pr.type))
            throw IoError(where + " face property CellEntityIds is not an integer type");
          il = static_cast<int>(k);
        }
      }
      if (iv < 0) throw IoError(where + " face element lacks a vertex_indices list");
      mesh.triangles.reserve(bounded(e.count));
      std::vector<int32_t> poly;
      for (int64_t i = 0; i < e.count; ++i) {
        int32_t label = 0;
        poly.clear();
        for (size_t k = 0; k < e.props.size(); ++k) {
          const Property& pr = e.props[k];
          if (pr.is_list) {
            const int64_t n = rd.read_int(pr.count_type);
            if (n < 0 || n > 1000000)
              throw IoError(where + " face " + std::to_string(i) + " has an invalid vertex count");
            for (int64_t j = 0; j < n; ++j) {
              if (static_cast<int>(k) == iv)
                poly.push_back(static_cast<int32_t>(rd.read_int(pr.type)));
              else
                rd.read(pr.type);
            }
            continue;
          }
          if (static_cast<int>(k) == il)
            label = static_cast<int32_t>(rd.read_int(pr.type));
          else
            rd.read(pr.type);
        }
        for (size_t j = 1; j + 1 < poly.size(); ++j) {
          mesh.triangles.push_back({poly[0], poly[j], poly[j + 1]});
          if (il >= 0) mesh.face_labels.push_back(label);
        }
      }
    } else if (!e.props.empty()) {  // an element without properties holds no data
      for (int64_t i = 0; i < e.count; ++i)
        for (const Property& pr : e.props) {
          if (pr.is_list) {
            const int64_t n = rd.read_int(pr.count_type);
            for (int64_t j = 0; j < n; ++j) rd.read(pr.type);
          } else {
            rd.read(pr.type);
          }
        }
    }
  }
  if (!have_vertices) throw IoError(where + " file has no vertex element");
  const int32_t nv = mesh.num_vertices();
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int32_t v : mesh.triangles[t])
      if (v < 0 || v >= nv)
        throw IoError(where + " face " + std::to_string(t) + " refers to vertex " +
                      std::to_string(v) + " but there are " + std::to_string(nv) + " vertices");
  return mesh;
}

void write_ply(const TriMesh& mesh, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError(path + ": cannot open for writing");
  out << "ply\nformat binary_little_endian 1.0\ncomment written by arbormesh\n"
      << "element vertex " << mesh.points.size() << "\n"
      << "property double x\nproperty double y\nproperty double z\n"
      << "element face " << mesh.triangles.size() << "\n"
      << "property list uchar int vertex_indices\n";
  if (mesh.has_labels()) out << "property int CellEntityIds\n";
  out << "end_header\n";

  const bool swap = !host_is_little();
  std::vector<char> buf;
  auto put = [&](const void* p, int n) {
    const char* c = static_cast<const char*>(p);
    const size_t at = buf.size();
    buf.insert(buf.end(), c, c + n);
    if (swap) std::reverse(buf.begin() + at, buf.end());
  };
  buf.reserve(mesh.points.size() * 24 + mesh.triangles.size() * 17);
  for (const Vec3& p : mesh.points)
    for (int k = 0; k < 3; ++k) put(&p[k], 8);
  const uint8_t three = 3;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    put(&three, 1);
    for (int k = 0; k < 3; ++k) put(&mesh.triangles[t][k], 4);
    if (mesh.has_labels()) put(&mesh.face_labels[t], 4);
  }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  out.close();
  if (!out) throw IoError(path + ": write failed");
}

}  // namespace arbor
