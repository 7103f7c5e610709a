#include "workflows/dihedral_histogram.h"

#include <vtkCellType.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/errors.h"
#include "surface/vtk_convert.h"
#include "volume/quality.h"

namespace arbor {

DihedralHistogram dihedral_histogram_vtu(const std::string& vtu_path, double bin_deg) {
  if (!(bin_deg > 0 && bin_deg <= 180))
    throw InvalidInput("dihedral histogram: bin width must be in (0, 180] degrees");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(vtu_path, ec)) throw IoError(vtu_path + ": no such file");
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  vtkSmartPointer<VtkErrorObserver> errors =
      vtkSmartPointer<VtkErrorObserver>::Take(VtkErrorObserver::New());
  errors->watch(reader);
  reader->SetFileName(vtu_path.c_str());
  reader->Update();
  if (errors->failed()) throw IoError(vtu_path + ": " + errors->message());
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (grid == nullptr || grid->GetPoints() == nullptr) throw IoError(vtu_path + ": no points");

  DihedralHistogram h;
  h.bin_deg = bin_deg;
  const size_t bins = static_cast<size_t>(std::ceil(180.0 / bin_deg - 1e-9));
  h.min_counts.assign(bins, 0);
  h.max_counts.assign(bins, 0);
  auto bin_of = [&](double deg) {
    const double b = std::floor(std::clamp(deg, 0.0, 180.0) / bin_deg);
    return std::min(bins - 1, static_cast<size_t>(b));
  };
  vtkPoints* pts = grid->GetPoints();
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
    if (grid->GetCellType(c) != VTK_TETRA) continue;
    grid->GetCellPoints(c, ids);
    Vec3 p[4];
    for (int k = 0; k < 4; ++k) pts->GetPoint(ids->GetId(k), p[k].data());
    double lo = 0, hi = 0;
    tet_dihedral_range_deg(p[0], p[1], p[2], p[3], lo, hi);
    ++h.min_counts[bin_of(lo)];
    ++h.max_counts[bin_of(hi)];
    ++h.tets;
  }
  return h;
}

}  // namespace arbor
