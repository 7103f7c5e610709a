#include "surface/frame.h"

#include <vtkAbstractArray.h>
#include <vtkFieldData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataReader.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <atomic>
#include <cctype>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace arbor {
namespace {
std::atomic<int> g_frame{static_cast<int>(Frame::lps)};
}  // namespace

Frame parse_frame(const std::string& text) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (t == "lps") return Frame::lps;
  if (t == "ras") return Frame::ras;
  throw InvalidInput("surface.frame: '" + text + "' is not lps or ras");
}

const char* frame_name(Frame f) { return f == Frame::ras ? "RAS" : "LPS"; }

void convert_frame(std::vector<Vec3>& points, Frame from, Frame to) {
  if (from == to) return;
  for (Vec3& p : points) p.x() = -p.x(), p.y() = -p.y();
}

Frame output_frame() { return static_cast<Frame>(g_frame.load()); }
void set_output_frame(Frame f) { g_frame.store(static_cast<int>(f)); }

Frame read_surface_frame(const std::string& path) {
  const std::string ext = path_extension(path);
  vtkSmartPointer<vtkPolyData> poly;
  if (ext == ".vtp") {
    auto r = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    r->SetFileName(path.c_str());
    r->Update();
    poly = r->GetOutput();
  } else if (ext == ".vtk") {
    auto r = vtkSmartPointer<vtkPolyDataReader>::New();
    r->SetFileName(path.c_str());
    r->Update();
    poly = r->GetOutput();
  } else {
    return Frame::lps;
  }
  if (!poly) throw IoError(path + ": cannot read");
  auto* a = vtkStringArray::SafeDownCast(poly->GetFieldData()->GetAbstractArray("Frame"));
  if (a == nullptr || a->GetNumberOfValues() < 1) return Frame::lps;
  return a->GetValue(0) == "RAS" ? Frame::ras : Frame::lps;
}

}  // namespace arbor
