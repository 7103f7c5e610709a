#include "surface/mesh_io.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkLogger.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkOBJWriter.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkPoints.h>
#include <vtkPolyDataReader.h>
#include <vtkPolyDataWriter.h>
#include <vtkSTLReader.h>
#include <vtkSTLWriter.h>
#include <vtkStringArray.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <type_traits>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/isolate.h"
#include "core/log.h"
#include "surface/frame.h"
#include "surface/ply_io.h"
#include "surface/vtk_convert.h"

namespace fs = std::filesystem;

namespace arbor {
namespace {

const char* kFormats = ".stl, .vtp, .vtk, .obj or .ply";

// The string field array "Frame" = "LPS" / "RAS" (surface/frame.h).
void add_frame_field(vtkPolyData* poly, Frame f) {
  auto a = vtkSmartPointer<vtkStringArray>::New();
  a->SetName("Frame");
  a->InsertNextValue(frame_name(f));
  poly->GetFieldData()->AddArray(a);
}

// VTK messages may span lines; the CLI prints one line per error.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// Some VTK readers report through free functions (vtkGenericWarningMacro: "Error reading
// binary data!") that no observer sees and that print straight to stderr. While a reader
// runs, this output window keeps the first such message instead of printing it.
class CaptureWindow : public vtkOutputWindow {
 public:
  static CaptureWindow* New();
  vtkTypeMacro(CaptureWindow, vtkOutputWindow);
  void DisplayText(const char* t) override { keep(t); }
  void DisplayErrorText(const char* t) override { keep(t); }
  void DisplayWarningText(const char* t) override { keep(t); }
  void DisplayGenericWarningText(const char* t) override { keep(t); }
  void DisplayDebugText(const char*) override {}
  /// The last non-empty line of the first message ("Error reading binary data!").
  const std::string& first() const { return first_; }

 private:
  void keep(const char* t) {
    if (!first_.empty() || t == nullptr) return;
    std::string s(t);
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    first_ = s.substr(s.rfind('\n') == std::string::npos ? 0 : s.rfind('\n') + 1);
  }
  std::string first_;
};
vtkStandardNewMacro(CaptureWindow);

class OutputCapture {
 public:
  OutputCapture() : saved_(vtkOutputWindow::GetInstance()) {
    vtkOutputWindow::SetInstance(window_);
  }
  ~OutputCapture() { vtkOutputWindow::SetInstance(saved_); }
  const std::string& first() const { return window_->first(); }

 private:
  vtkSmartPointer<vtkOutputWindow> saved_;
  vtkNew<CaptureWindow> window_;
};

// Runs a VTK reader and returns its output, rethrowing VTK error events (and errors the
// reader printed instead of raising) as IoError.
template <class ReaderT>
vtkSmartPointer<vtkPolyData> run_reader(ReaderT* reader, const std::string& path) {
  auto obs = vtkSmartPointer<VtkErrorObserver>::New();
  obs->watch(reader);
  reader->SetFileName(path.c_str());
  const OutputCapture capture;
  // The same messages also go to VTK's logger, which prints them: silence it meanwhile.
  const vtkLogger::Verbosity verbosity = vtkLogger::GetCurrentVerbosityCutoff();
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  reader->Update();
  vtkLogger::SetStderrVerbosity(verbosity);
  if (obs->failed()) throw IoError(path + ": cannot read the file: " + one_line(obs->message()));
  if (capture.first().find("rror") != std::string::npos)
    throw IoError(path + ": cannot read the file: " + one_line(capture.first()));
  vtkSmartPointer<vtkPolyData> out = reader->GetOutput();
  if (out == nullptr) throw IoError(path + ": the reader produced no surface");
  return out;
}

// The polygons of `poly` (the triangles of `mesh`) stored as Int32 offsets and
// connectivity: half the bytes of vtkIdType. Precondition: validate_mesh(mesh).
void use_32bit_cells(vtkPolyData* poly, const TriMesh& mesh) {
  const vtkIdType nt = mesh.num_triangles();
  auto offsets = vtkSmartPointer<vtkCellArray::ArrayType32>::New();
  auto conn = vtkSmartPointer<vtkCellArray::ArrayType32>::New();
  offsets->SetNumberOfValues(nt + 1);
  conn->SetNumberOfValues(3 * nt);
  vtkTypeInt32* o = offsets->GetPointer(0);
  for (vtkIdType t = 0; t <= nt; ++t) o[t] = static_cast<vtkTypeInt32>(3 * t);
  static_assert(sizeof(Tri) == 3 * sizeof(vtkTypeInt32), "Tri must be three packed int32");
  if (nt > 0)
    std::memcpy(conn->GetPointer(0), mesh.triangles.data(), sizeof(Tri) * static_cast<size_t>(nt));
  poly->GetPolys()->SetData(offsets, conn);
}

template <class WriterT>
void run_writer(WriterT* writer, vtkPolyData* poly, const std::string& temp,
                const std::string& path) {
  auto obs = vtkSmartPointer<VtkErrorObserver>::New();
  obs->watch(writer);
  writer->SetInputData(poly);
  writer->SetFileName(temp.c_str());
  const int ok = writer->Write();
  if (ok != 1 || obs->failed())
    throw IoError(path + ": cannot write the file" +
                  (obs->failed() ? ": " + obs->message() : std::string()));
}

// A binary STL announces its triangle count in its 84-byte header and then holds 50
// bytes per triangle. VTK reads a shorter file without complaint (a partial surface), and
// allocates for the announced count first (a corrupt count of 10^9 is 36 GB). VTK takes
// a file for binary when 5 % or more of its first 256 bytes are not text (bytes other
// than 0x20-0x7F, tab, CR, LF: kwsys' DetectFileType); the same rule is applied here so
// that every file VTK will read as binary has its size checked first.
void check_binary_stl_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[256] = {};
  in.read(head, sizeof head);
  const std::streamsize got = in.gcount();
  std::streamsize non_text = 0;
  for (std::streamsize i = 0; i < got; ++i) {
    const unsigned char c = static_cast<unsigned char>(head[i]);
    non_text += !((c >= 0x20 && c <= 0x7F) || c == '\n' || c == '\r' || c == '\t');
  }
  if (got == 0 || static_cast<double>(non_text) / static_cast<double>(got) < 0.05) return;  // ASCII
  std::error_code ec;
  const uint64_t size = fs::file_size(path, ec);
  if (ec) return;
  if (got < 84)
    throw IoError(path + ": not an STL file (binary bytes, and " + std::to_string(size) +
                  " bytes are shorter than a binary STL header of 84)");
  uint32_t count = 0;
  std::memcpy(&count, head + 80, 4);  // little-endian, as is the host (x86-64, arm64)
  const uint64_t need = 84 + 50 * static_cast<uint64_t>(count);
  if (size < need)
    throw IoError(path + ": binary STL announces " + std::to_string(count) + " triangles (" +
                  std::to_string(need) + " bytes) but the file has " + std::to_string(size) +
                  " bytes (truncated?)");
}

// Runs the VTK reader for `ext` (in the reader process, see read_any).
vtkSmartPointer<vtkPolyData> read_with_vtk(const std::string& path, const std::string& ext) {
  if (ext == ".stl") {
    // Each triangle's own three corners: merge_coincident_points (a hash of the exact
    // coordinates) joins them afterwards, faster than VTK's point locator.
    auto r = vtkSmartPointer<vtkSTLReader>::New();
    r->MergingOff();
    return run_reader(r.Get(), path);
  }
  if (ext == ".vtp") {
    auto r = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    if (!r->CanReadFile(path.c_str())) throw IoError(path + ": not a VTK XML PolyData (.vtp) file");
    return run_reader(r.Get(), path);
  }
  if (ext == ".vtk") {
    auto r = vtkSmartPointer<vtkPolyDataReader>::New();
    auto obs = vtkSmartPointer<VtkErrorObserver>::New();
    obs->watch(r);  // so that the header check reports to us, not to VTK's log
    r->SetFileName(path.c_str());
    if (!r->IsFilePolyData())
      throw IoError(path + ": not a legacy VTK file holding POLYDATA" +
                    (obs->failed() ? " (" + one_line(obs->message()) + ")" : std::string()));
    return run_reader(r.Get(), path);
  }
  auto r = vtkSmartPointer<vtkOBJReader>::New();
  return run_reader(r.Get(), path);
}

// What a VTK reader produced, as flat arrays that cross the pipe from the reader process:
// points, the polygon and strip cell arrays (offsets + connectivity), the numbers of
// vertex and line cells (cell data counts them first) and CellEntityIds, if any. Each array
// is its length, the width of its values in bytes, then the values as they lie in VTK's
// memory (ids of 4 or 8 bytes: vtkCellArray stores either), so that nothing is converted
// on the way and the parent reads them where they arrived.
constexpr size_t kArrayHeader = 2 * sizeof(uint64_t);

// A run of values inside the received bytes (unaligned: read by memcpy).
template <class T>
struct View {
  const char* p = nullptr;
  size_t n = 0;
  size_t width = sizeof(T);  // integer ids: 4 or 8
  size_t size() const { return n; }
  T operator[](size_t i) const {
    if constexpr (std::is_integral_v<T>) {
      if (width == 4) {
        int32_t v;
        std::memcpy(&v, p + 4 * i, 4);
        return static_cast<T>(v);
      }
    }
    T v;
    std::memcpy(&v, p + sizeof(T) * i, sizeof(T));
    return v;
  }
};

// Where serialize() writes, in a buffer sized beforehand.
struct Writer {
  std::string& out;
  size_t at = 0;
  char* begin(uint64_t n, uint64_t width) {
    std::memcpy(&out[at], &n, sizeof n);
    std::memcpy(&out[at + sizeof n], &width, sizeof width);
    char* data = &out[at + kArrayHeader];
    at += kArrayHeader + n * width;
    return data;
  }
};

// The storage of a vtkCellArray's offsets or connectivity: Int64 or Int32 as they are,
// anything else as Int64.
uint64_t id_width(vtkDataArray* a) {
  if (auto* a32 = vtkTypeInt32Array::FastDownCast(a); a32 && a32->GetNumberOfComponents() == 1)
    return 4;
  return 8;
}
void put_ids(Writer& w, vtkDataArray* a) {
  const uint64_t n = a ? static_cast<uint64_t>(a->GetNumberOfTuples()) : 0;
  const uint64_t width = a ? id_width(a) : 8;
  char* d = w.begin(n, width);
  if (n == 0) return;
  if (auto* a64 = vtkTypeInt64Array::FastDownCast(a); a64 && a64->GetNumberOfComponents() == 1) {
    std::memcpy(d, a64->GetPointer(0), n * 8);
  } else if (width == 4) {
    std::memcpy(d, vtkTypeInt32Array::FastDownCast(a)->GetPointer(0), n * 4);
  } else {
    for (uint64_t i = 0; i < n; ++i) {
      const int64_t v = static_cast<int64_t>(a->GetTuple1(static_cast<vtkIdType>(i)));
      std::memcpy(d + 8 * i, &v, 8);
    }
  }
}

std::string serialize(vtkPolyData* poly) {
  vtkDataArray* coords = poly->GetPoints() ? poly->GetPoints()->GetData() : nullptr;
  const uint64_t np = static_cast<uint64_t>(poly->GetNumberOfPoints());
  vtkDataArray* ids = poly->GetCellData()->GetArray("CellEntityIds");
  const uint64_t n_labels =
      ids ? static_cast<uint64_t>(ids->GetNumberOfTuples() * ids->GetNumberOfComponents()) : 0;
  std::vector<vtkDataArray*> cell_arrays;
  for (vtkCellArray* cells : {poly->GetPolys(), poly->GetStrips()}) {
    cell_arrays.push_back(cells ? cells->GetOffsetsArray() : nullptr);
    cell_arrays.push_back(cells ? cells->GetConnectivityArray() : nullptr);
  }
  // Points, counts, shape and labels, then the four cell arrays.
  size_t total = 4 * kArrayHeader + 3 * np * 8 + 2 * 8 + 2 * 8 + n_labels * 8;
  for (vtkDataArray* a : cell_arrays)
    total += kArrayHeader + (a ? static_cast<size_t>(a->GetNumberOfTuples()) * id_width(a) : 0);
  std::string out(total, '\0');
  Writer w{out};
  char* xyz = w.begin(3 * np, 8);
  if (auto* d = vtkDoubleArray::FastDownCast(coords);
      d && d->GetNumberOfComponents() == 3 && np > 0) {
    std::memcpy(xyz, d->GetPointer(0), 3 * np * 8);
  } else if (auto* f = vtkFloatArray::FastDownCast(coords);
             f && f->GetNumberOfComponents() == 3 && np > 0) {
    const float* q = f->GetPointer(0);
    for (uint64_t i = 0; i < 3 * np; ++i) {
      const double v = q[i];
      std::memcpy(xyz + 8 * i, &v, 8);
    }
  } else {
    for (uint64_t i = 0; i < np; ++i) {
      double x[3];
      poly->GetPoint(static_cast<vtkIdType>(i), x);
      std::memcpy(xyz + 24 * i, x, 24);
    }
  }
  for (vtkDataArray* a : cell_arrays) put_ids(w, a);
  const int64_t counts[2] = {poly->GetNumberOfVerts(), poly->GetNumberOfLines()};
  std::memcpy(w.begin(2, 8), counts, sizeof counts);
  const int64_t shape[2] = {ids ? 1 : 0, ids ? ids->GetNumberOfComponents() : 0};
  std::memcpy(w.begin(2, 8), shape, sizeof shape);
  char* labels = w.begin(n_labels, 8);
  if (ids) {
    const int nc = ids->GetNumberOfComponents();
    for (vtkIdType t = 0; t < ids->GetNumberOfTuples(); ++t)
      for (int c = 0; c < nc; ++c) {
        const double v = ids->GetComponent(t, c);
        std::memcpy(labels + 8 * static_cast<size_t>(t * nc + c), &v, 8);
      }
  }
  if (w.at != out.size()) throw StageError("surface reader: the answer was sized wrongly");
  return out;
}

vtkSmartPointer<vtkCellArray> cell_array(const View<int64_t>& offsets, const View<int64_t>& conn) {
  auto o = vtkSmartPointer<vtkIdTypeArray>::New();
  auto c = vtkSmartPointer<vtkIdTypeArray>::New();
  o->SetNumberOfValues(static_cast<vtkIdType>(offsets.size()));
  c->SetNumberOfValues(static_cast<vtkIdType>(conn.size()));
  for (size_t i = 0; i < offsets.size(); ++i) o->SetValue(static_cast<vtkIdType>(i), offsets[i]);
  for (size_t i = 0; i < conn.size(); ++i) c->SetValue(static_cast<vtkIdType>(i), conn[i]);
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  if (offsets.size() > 0) cells->SetData(o, c);
  return cells;
}

// The flat arrays of serialize(), back in the parent process: views into `bytes`.
struct FlatSurface {
  FlatSurface() = default;
  FlatSurface(const FlatSurface&) = delete;
  FlatSurface& operator=(const FlatSurface&) = delete;
  std::string bytes;
  View<double> xyz;
  View<int64_t> poly_offsets, poly_conn, strip_offsets, strip_conn;
  View<int64_t> counts;  // vertex cells, line cells
  View<int64_t> shape;   // {has CellEntityIds, its components}
  View<double> labels;
};

// Fills `f` in place (its views point into its own bytes, which must not move after);
// `what` names the file in the error for an answer that is not serialize()'s.
void parse(std::string in, FlatSurface& f, const std::string& what) {
  f.bytes = std::move(in);
  size_t at = 0;
  auto next = [&](auto& view) {
    uint64_t n = 0, width = 0;
    if (at + kArrayHeader > f.bytes.size())
      throw StageError(what + ": the reader's answer is truncated");
    std::memcpy(&n, f.bytes.data() + at, sizeof n);
    std::memcpy(&width, f.bytes.data() + at + sizeof n, sizeof width);
    at += kArrayHeader;
    if ((width != 4 && width != 8) || n > (f.bytes.size() - at) / width)
      throw StageError(what + ": the reader's answer is malformed");
    view.p = f.bytes.data() + at;
    view.n = static_cast<size_t>(n);
    view.width = static_cast<size_t>(width);
    at += n * width;
  };
  next(f.xyz);
  next(f.poly_offsets);
  next(f.poly_conn);
  next(f.strip_offsets);
  next(f.strip_conn);
  next(f.counts);
  next(f.shape);
  next(f.labels);
  if (at != f.bytes.size()) throw StageError(what + ": the reader's answer is malformed");
}

vtkSmartPointer<vtkPolyData> to_polydata(const FlatSurface& f) {
  const View<double>& xyz = f.xyz;
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(xyz.size() / 3));
  for (size_t i = 0; i < xyz.size() / 3; ++i)
    points->SetPoint(static_cast<vtkIdType>(i), xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(cell_array(f.poly_offsets, f.poly_conn));
  poly->SetStrips(cell_array(f.strip_offsets, f.strip_conn));
  // Vertex and line cells only count (cell data lists them first): empty cells stand in.
  for (int k = 0; k < 2; ++k) {
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    for (int64_t i = 0; i < f.counts[k]; ++i)
      cells->InsertNextCell(0, static_cast<const vtkIdType*>(nullptr));
    if (k == 0)
      poly->SetVerts(cells);
    else
      poly->SetLines(cells);
  }
  if (f.shape[0] == 1) {
    auto ids = vtkSmartPointer<vtkDoubleArray>::New();
    ids->SetName("CellEntityIds");
    ids->SetNumberOfComponents(static_cast<int>(f.shape[1]));
    if (f.shape[1] > 0)
      ids->SetNumberOfTuples(
          static_cast<vtkIdType>(f.labels.size() / static_cast<size_t>(f.shape[1])));
    for (size_t i = 0; i < f.labels.size(); ++i)
      ids->SetValue(static_cast<vtkIdType>(i), f.labels[i]);
    poly->GetCellData()->AddArray(ids);
  }
  return poly;
}

// The common case, a file of triangles only (no strips, every polygon of 3 points, one
// label per polygon or none), straight to a TriMesh: the same checks, messages and result
// as from_vtk(to_polydata(f)) without building a vtkPolyData again. False (nothing done)
// for any other file, which then takes that way.
bool direct_triangles(const FlatSurface& f, const std::string& what, TriMesh& mesh) {
  const View<int64_t>& off = f.poly_offsets;
  const size_t nc = off.size() < 2 ? 0 : off.size() - 1;
  if (nc == 0 || f.strip_offsets.size() > 1 || f.poly_conn.size() != 3 * nc)
    return false;  // no strip cells
  for (size_t c = 0; c <= nc; ++c)
    if (off[c] != static_cast<int64_t>(3 * c)) return false;
  if (f.shape[0] == 1 && (f.shape[1] != 1 || f.labels.size() < f.counts[0] + f.counts[1] + nc))
    return false;
  const int64_t n_points = static_cast<int64_t>(f.xyz.size() / 3);
  const int64_t cell_offset = f.counts[0] + f.counts[1];
  for (size_t i = 0; i < f.poly_conn.size(); ++i) {
    const int64_t id = f.poly_conn[i];
    if (id < 0 || id >= n_points)
      throw InvalidInput(what + ": cell " +
                         std::to_string(cell_offset + static_cast<int64_t>(i / 3)) +
                         " refers to point " + std::to_string(id) + " but there are " +
                         std::to_string(n_points) + " points");
  }
  if (n_points > std::numeric_limits<int32_t>::max())
    throw InvalidInput(what + ": " + std::to_string(n_points) +
                       " points, more than arbormesh handles (2^31 - 1)");
  std::vector<int32_t> labels;
  if (f.shape[0] == 1) {
    labels.resize(nc);
    for (size_t c = 0; c < nc; ++c) {
      const double v = f.labels[static_cast<size_t>(cell_offset) + c];
      if (!std::isfinite(v) || v != std::floor(v) || std::abs(v) > 2147483647.0)
        throw InvalidInput(what + ": cell array CellEntityIds value " + std::to_string(v) +
                           " of cell " + std::to_string(cell_offset + static_cast<int64_t>(c)) +
                           " is not an Int32 integer");
      labels[c] = static_cast<int32_t>(v);
    }
  }
  mesh.points.resize(static_cast<size_t>(n_points));
  for (size_t i = 0; i < mesh.points.size(); ++i)
    mesh.points[i] = Vec3(f.xyz[3 * i], f.xyz[3 * i + 1], f.xyz[3 * i + 2]);
  mesh.triangles.reserve(nc);
  if (!labels.empty()) mesh.face_labels.reserve(nc);
  for (size_t c = 0; c < nc; ++c) {
    const Tri t{static_cast<int32_t>(f.poly_conn[3 * c]),
                static_cast<int32_t>(f.poly_conn[3 * c + 1]),
                static_cast<int32_t>(f.poly_conn[3 * c + 2])};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    mesh.triangles.push_back(t);
    if (!labels.empty()) mesh.face_labels.push_back(labels[c]);
  }
  return true;
}

// VTK's readers crash on some malformed files (null dereferences in vtkXMLDataReader and
// vtkDataReader, a double free in vtkOBJReader: found by tests/fuzz/), so they run in a
// child process (core/isolate.h); the surface comes back as flat arrays and is checked
// and converted here.
TriMesh read_any(const std::string& path, const std::string& ext) {
  if (ext == ".ply") return read_ply(path);
  if (ext == ".stl") check_binary_stl_size(path);
  FlatSurface flat;
  parse(run_isolated([&] { return serialize(read_with_vtk(path, ext)); }, path), flat, path);
  TriMesh mesh;
  if (direct_triangles(flat, path, mesh)) return mesh;
  return from_vtk(to_polydata(flat), path);
}

}  // namespace

namespace {

// A hash of the exact coordinates; -0.0 hashes as 0.0 (they compare equal).
uint64_t point_hash(const Vec3& p) {
  uint64_t h = 0x9E3779B97F4A7C15ull;
  for (int k = 0; k < 3; ++k) {
    const double d = p[k] == 0.0 ? 0.0 : p[k];
    uint64_t b = 0;
    std::memcpy(&b, &d, sizeof b);
    h ^= b + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
  }
  return h;
}

}  // namespace

TriMesh merge_coincident_points(TriMesh mesh) {
  const int32_t nv = mesh.num_vertices();
  // rep[v] = first (lowest) index with the same coordinates: an open-addressing table of
  // first occurrences, filled in index order (the table's layout never changes the result).
  std::vector<int32_t> rep(nv);
  bool merged = false;
  {
    size_t size = 16;
    while (size < 2 * static_cast<size_t>(nv)) size *= 2;
    const size_t mask = size - 1;
    std::vector<int32_t> slot(size, -1);
    for (int32_t v = 0; v < nv; ++v) {
      size_t h = point_hash(mesh.points[v]) & mask;
      rep[v] = v;
      for (; slot[h] >= 0; h = (h + 1) & mask)
        if (mesh.points[slot[h]] == mesh.points[v]) {
          rep[v] = slot[h];
          merged = true;
          break;
        }
      if (rep[v] == v) slot[h] = v;
    }
  }
  // Already shared (VTP/VTK/PLY/OBJ with an index): nothing to do when no triangle then
  // repeats a vertex and every point is used.
  if (!merged) {
    bool clean = true;
    std::vector<char> used(nv, 0);
    for (const Tri& f : mesh.triangles) {
      clean = clean && f[0] != f[1] && f[1] != f[2] && f[0] != f[2];
      used[f[0]] = used[f[1]] = used[f[2]] = 1;
    }
    if (clean && std::find(used.begin(), used.end(), 0) == used.end()) return mesh;
  }
  TriMesh out;
  out.triangles.reserve(mesh.triangles.size());
  std::vector<int32_t> new_index(nv, -1);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    Tri f = mesh.triangles[t];
    for (int32_t& v : f) v = rep[v];
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
    out.triangles.push_back(f);
    if (mesh.has_labels()) out.face_labels.push_back(mesh.face_labels[t]);
  }
  // Number the kept points in their original order (memory order of the file).
  for (const Tri& f : out.triangles)
    for (int32_t v : f) new_index[v] = 0;
  for (int32_t v = 0; v < nv; ++v)
    if (new_index[v] == 0) {
      new_index[v] = static_cast<int32_t>(out.points.size());
      out.points.push_back(mesh.points[v]);
    }
  for (Tri& f : out.triangles)
    for (int32_t& v : f) v = new_index[v];
  return out;
}

TriMesh read_surface(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw IoError(path + ": is a folder, not a surface file");
  const std::string ext = path_extension(path);
  if (ext != ".stl" && ext != ".vtp" && ext != ".vtk" && ext != ".obj" && ext != ".ply")
    throw IoError(path + ": unsupported surface extension \"" + ext + "\" (expected " + kFormats +
                  ")");
  if (fs::file_size(path, ec) == 0 && !ec) throw IoError(path + ": the file is empty (0 bytes)");

  TriMesh raw = read_any(path, ext);
  if (raw.triangles.empty()) throw InvalidInput(path + ": the surface is empty (no triangles)");
  // Finite coordinates and valid indices first: merging hashes the coordinates.
  for (size_t i = 0; i < raw.points.size(); ++i)
    if (!raw.points[i].allFinite()) {
      const Vec3& p = raw.points[i];
      throw InvalidInput(path + ": vertex " + std::to_string(i) + " has a non-finite coordinate (" +
                         std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
                         std::to_string(p.z()) + ")");
    }
  const int32_t nv = raw.num_vertices();
  for (size_t t = 0; t < raw.triangles.size(); ++t)
    for (int32_t v : raw.triangles[t])
      if (v < 0 || v >= nv)
        throw InvalidInput(path + ": triangle " + std::to_string(t) + " refers to vertex " +
                           std::to_string(v) + " but there are " + std::to_string(nv) +
                           " vertices");
  TriMesh mesh = merge_coincident_points(std::move(raw));
  validate_mesh(mesh, path);
  log_detail("read " + path + ": " + std::to_string(mesh.num_vertices()) + " vertices, " +
             std::to_string(mesh.num_triangles()) + " triangles" +
             (mesh.has_labels() ? ", with CellEntityIds" : ""));
  return mesh;
}

void write_surface(const TriMesh& mesh, const std::string& path) {
  validate_mesh(mesh, path);
  const std::string ext = path_extension(path);
  if (ext != ".stl" && ext != ".vtp" && ext != ".vtk" && ext != ".obj" && ext != ".ply")
    throw IoError(path + ": unsupported surface extension \"" + ext + "\" (expected " + kFormats +
                  ")");
  AtomicOutput out(path);
  const std::string& tmp = out.temp_path();
  if (ext == ".ply") {
    write_ply(mesh, tmp);
  } else {
    vtkSmartPointer<vtkPolyData> poly = to_vtk(mesh);
    if (ext == ".vtp" || ext == ".vtk") add_frame_field(poly, output_frame());
    if (ext == ".stl") {
      auto w = vtkSmartPointer<vtkSTLWriter>::New();
      w->SetFileTypeToBinary();
      run_writer(w.Get(), poly, tmp, path);
    } else if (ext == ".vtp") {
      // Appended raw binary, uncompressed (no base64, no zlib), with Int32 offsets and
      // connectivity: what every VTK XML reader (ParaView, VMTK, meshio) reads, written
      // and read at the disk's speed (docs/performance.md: zlib level 1 is 7x slower to
      // write for a file 1.6x smaller, VTK's default base64 + zlib 20x slower).
      use_32bit_cells(poly, mesh);
      auto w = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
      w->SetDataModeToAppended();
      w->EncodeAppendedDataOff();
      w->SetCompressorTypeToNone();
      w->SetHeaderTypeToUInt64();  // arrays over 4 GiB
      run_writer(w.Get(), poly, tmp, path);
    } else if (ext == ".vtk") {
      auto w = vtkSmartPointer<vtkPolyDataWriter>::New();
      w->SetFileTypeToBinary();
      run_writer(w.Get(), poly, tmp, path);
    } else {
      auto w = vtkSmartPointer<vtkOBJWriter>::New();
      run_writer(w.Get(), poly, tmp, path);
    }
  }
  out.commit();
}

}  // namespace arbor
