#include "volume/internal/vtk_xml.h"

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkDataObject.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkPoints.h>
#include <vtkStringArray.h>
#include <vtkXMLWriter.h>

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
  auto p = vtkSmartPointer<vtkPoints>::New();
  p->SetDataTypeToDouble();
  p->SetNumberOfPoints(static_cast<vtkIdType>(points.size()));
  for (size_t i = 0; i < points.size(); ++i)
    p->SetPoint(static_cast<vtkIdType>(i), points[i].x(), points[i].y(), points[i].z());
  return p;
}

vtkSmartPointer<vtkIntArray> int_array(const char* name, const std::vector<int32_t>& values) {
  auto a = vtkSmartPointer<vtkIntArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(1);
  a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  for (size_t i = 0; i < values.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), values[i]);
  return a;
}

vtkSmartPointer<vtkCellArray> cells(const int32_t* corners, int64_t count, int width) {
  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  offsets->SetNumberOfTuples(count + 1);
  auto conn = vtkSmartPointer<vtkIdTypeArray>::New();
  conn->SetNumberOfTuples(count * width);
  for (int64_t c = 0; c <= count; ++c) offsets->SetValue(c, c * width);
  for (int64_t i = 0; i < count * width; ++i) conn->SetValue(i, corners[i]);
  auto ca = vtkSmartPointer<vtkCellArray>::New();
  ca->SetData(offsets, conn);
  return ca;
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
  writer->SetCompressorTypeToZLib();
  const int ok = writer->Write();
  writer->RemoveObserver(cb);
  if (ok != 1 || !sink.text.empty())
    throw IoError(path + ": cannot write" + (sink.text.empty() ? "" : ": " + sink.text));
  out.commit();
}

}  // namespace arbor::vtk_xml
