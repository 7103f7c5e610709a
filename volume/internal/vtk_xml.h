// Private to the volume module's .cpp files (never included by a public header): small
// helpers to build VTK data sets from flat arrays and write them atomically.
#pragma once

#include <vtkSmartPointer.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/tri_mesh.h"

class vtkDataObject;
class vtkIntArray;
class vtkPoints;
class vtkXMLWriter;
class vtkCellArray;

namespace arbor::vtk_xml {

/// Double-precision points (copied).
vtkSmartPointer<vtkPoints> make_points(const std::vector<Vec3>& points);

/// An Int32 array named `name` with one component.
vtkSmartPointer<vtkIntArray> int_array(const char* name, const std::vector<int32_t>& values);

/// `count` cells of `width` corners each from flat 0-based indices `corners`.
struct CellBlock {
  const int32_t* corners;
  int64_t count;
  int width;
};

/// The cells of `blocks` one after the other, with Int32 offsets and connectivity when the
/// connectivity fits (half the bytes of vtkIdType), Int64 otherwise.
vtkSmartPointer<vtkCellArray> cells(const std::vector<CellBlock>& blocks);

/// cells({{corners, count, width}}).
vtkSmartPointer<vtkCellArray> cells(const int32_t* corners, int64_t count, int width);

/// Writes `data` with `writer` (appended raw binary: no base64, no compression, UInt64
/// headers; what every VTK XML reader reads) to a temporary name and renames it onto
/// `path`, with the string field data array "Frame" = `frame` unless empty. VTK's error
/// events become IoError naming the path.
void write(vtkXMLWriter* writer, vtkDataObject* data, const std::string& path,
           const std::string& frame);

}  // namespace arbor::vtk_xml
