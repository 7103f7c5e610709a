// A 3-D image on a regular grid with its physical geometry, the hand-over between
// segmentation (ITK) and surface (VTK) so that neither module needs the other's types.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cstdint>
#include <vector>

namespace arbor {

/// World position of voxel index (i, j, k) = origin + direction · diag(spacing) · (i, j, k)
/// (ITK's convention, LPS world coordinates for medical images).
struct ImageGeometry {
  std::array<int64_t, 3> size{0, 0, 0};
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d spacing = Eigen::Vector3d::Ones();
  Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();

  int64_t num_voxels() const { return size[0] * size[1] * size[2]; }
  int64_t index(int64_t i, int64_t j, int64_t k) const { return i + size[0] * (j + size[1] * k); }
  Eigen::Vector3d to_world(const Eigen::Vector3d& ijk) const {
    return origin + direction * spacing.cwiseProduct(ijk);
  }
  Eigen::Vector3d to_index(const Eigen::Vector3d& world) const {
    return (direction.inverse() * (world - origin)).cwiseQuotient(spacing);
  }
  double voxel_volume() const { return spacing.prod(); }
};

/// Voxels in x-fastest order (i + nx·(j + ny·k)).
template <class T>
struct Image {
  ImageGeometry geometry;
  std::vector<T> voxels;

  T& at(int64_t i, int64_t j, int64_t k) { return voxels[geometry.index(i, j, k)]; }
  const T& at(int64_t i, int64_t j, int64_t k) const { return voxels[geometry.index(i, j, k)]; }
};

using MaskImage = Image<uint8_t>;  ///< 1 inside, 0 outside
using GrayImage = Image<float>;

}  // namespace arbor
