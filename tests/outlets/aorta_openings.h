// The ground truth of the shared VMTK aorta (../shared/data/vmtk-aorta, its README): the
// three openings of groundtruth_openings_from_open-ends.csv, shared by the outlet tests.
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/tri_mesh.h"

namespace arbor::test {

struct Opening {
  Vec3 center, normal;
  double radius;  ///< half the CSV's diameter
};

/// The rows of the CSV (header skipped): diameter in column 3, centre 4–6, normal 7–9.
inline std::vector<Opening> read_openings(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<Opening> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f;
    std::vector<double> v;
    while (std::getline(ss, f, ',')) v.push_back(std::stod(f));
    if (v.size() >= 11)
      out.push_back({Vec3(v[4], v[5], v[6]), Vec3(v[7], v[8], v[9]).normalized(), 0.5 * v[3]});
  }
  return out;
}

}  // namespace arbor::test
