#include "volume/internal/vtk_xml.h"

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkDataObject.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkPoints.h>
#include <vtkStringArray.h>
#include <vtkXMLWriter.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace arbor::vtk_xml {
namespace {

// Collects the text of VTK error events (which VTK would otherwise only print).
struct ErrorSink {
  std::string text;
  static void callback(vtkObject*, unsigned long, void* client, void* call_data) {
    auto* self = static_cast<ErrorSink*>(client);
    const char* msg = static_cast<const char*>(call_data);
    if (msg == nullptr) return;
    std::string m(msg);
    while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
    if (!self->text.empty()) self->text += "; ";
    self->text += m;
  }
};

}  // namespace

vtkSmartPointer<vtkPoints> make_points(const std::vector<Vec3>& points) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  auto xyz = vtkSmartPointer<vtkDoubleArray>::New();
  xyz->SetNumberOfComponents(3);
  xyz->SetNumberOfTuples(static_cast<vtkIdType>(points.size()));
  if (!points.empty()) std::memcpy(xyz->GetPointer(0), points.data(), sizeof(Vec3) * points.size());
  auto p = vtkSmartPointer<vtkPoints>::New();
  p->SetData(xyz);
  return p;
}

vtkSmartPointer<vtkIntArray> int_array(const char* name, const std::vector<int32_t>& values) {
  auto a = vtkSmartPointer<vtkIntArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(1);
  a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  if (!values.empty())
    std::memcpy(a->GetPointer(0), values.data(), sizeof(int32_t) * values.size());
  return a;
}

namespace {
// Offsets and connectivity of `blocks` in one array type (Int32 or Int64).
template <class Array>
vtkSmartPointer<vtkCellArray> fill_cells(const std::vector<CellBlock>& blocks, int64_t count,
                                         int64_t size) {
  using T = typename Array::ValueType;
  auto offsets = vtkSmartPointer<Array>::New();
  offsets->SetNumberOfValues(static_cast<vtkIdType>(count + 1));
  auto conn = vtkSmartPointer<Array>::New();
  conn->SetNumberOfValues(static_cast<vtkIdType>(size));
  T* o = offsets->GetPointer(0);
  T* c = conn->GetPointer(0);
  int64_t next = 0;
  for (const CellBlock& b : blocks) {
    for (int64_t i = 0; i < b.count; ++i) *o++ = static_cast<T>(next + i * b.width);
    const int64_t n = b.count * b.width;
    std::copy(b.corners, b.corners + n, c + next);
    next += n;
  }
  *o = static_cast<T>(next);
  auto ca = vtkSmartPointer<vtkCellArray>::New();
  ca->SetData(offsets, conn);
  return ca;
}
}  // namespace

vtkSmartPointer<vtkCellArray> cells(const std::vector<CellBlock>& blocks) {
  int64_t count = 0, size = 0;
  for (const CellBlock& b : blocks) count += b.count, size += b.count * b.width;
  if (size <= std::numeric_limits<vtkTypeInt32>::max())
    return fill_cells<vtkCellArray::ArrayType32>(blocks, count, size);
  return fill_cells<vtkCellArray::ArrayType64>(blocks, count, size);
}

vtkSmartPointer<vtkCellArray> cells(const int32_t* corners, int64_t count, int width) {
  return cells({CellBlock{corners, count, width}});
}

void write(vtkXMLWriter* writer, vtkDataObject* data, const std::string& path,
           const std::string& frame) {
  if (!frame.empty()) {
    auto a = vtkSmartPointer<vtkStringArray>::New();
    a->SetName("Frame");
    a->InsertNextValue(frame);
    data->GetFieldData()->AddArray(a);
  }
  AtomicOutput out(path);
  ErrorSink sink;
  auto cb = vtkSmartPointer<vtkCallbackCommand>::New();
  cb->SetCallback(&ErrorSink::callback);
  cb->SetClientData(&sink);
  writer->AddObserver(vtkCommand::ErrorEvent, cb);
  writer->SetInputData(data);
  writer->SetFileName(out.temp_path().c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToNone();
  writer->SetHeaderTypeToUInt64();  // arrays over 4 GiB
  const int ok = writer->Write();
  writer->RemoveObserver(cb);
  if (ok != 1 || !sink.text.empty())
    throw IoError(path + ": cannot write" + (sink.text.empty() ? "" : ": " + sink.text));
  out.commit();
}

}  // namespace arbor::vtk_xml
