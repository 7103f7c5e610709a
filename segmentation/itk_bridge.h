// Internal to segmentation/ (includes ITK): copies between arbor::Image and itk::Image.
// Not a public header: never include it from outside segmentation/*.cpp.
#pragma once

#include <itkImage.h>

#include "core/image.h"

namespace arbor::detail {

template <class T>
using ItkImage3 = itk::Image<T, 3>;

/// Copies geometry (origin, spacing, direction) and voxels into a new ITK image.
template <class T>
typename ItkImage3<T>::Pointer to_itk(const Image<T>& in) {
  auto out = ItkImage3<T>::New();
  typename ItkImage3<T>::RegionType region;
  typename ItkImage3<T>::SizeType size;
  typename ItkImage3<T>::PointType origin;
  typename ItkImage3<T>::SpacingType spacing;
  typename ItkImage3<T>::DirectionType direction;
  for (int a = 0; a < 3; ++a) {
    size[a] = static_cast<itk::SizeValueType>(in.geometry.size[a]);
    origin[a] = in.geometry.origin[a];
    spacing[a] = in.geometry.spacing[a];
    for (int b = 0; b < 3; ++b) direction(a, b) = in.geometry.direction(a, b);
  }
  region.SetSize(size);
  out->SetRegions(region);
  out->SetOrigin(origin);
  out->SetSpacing(spacing);
  out->SetDirection(direction);
  out->Allocate();
  std::copy(in.voxels.begin(), in.voxels.end(), out->GetBufferPointer());
  return out;
}

/// Geometry of an ITK image (its buffered region is assumed to start at index 0).
template <class ItkImageT>
ImageGeometry geometry_of(const ItkImageT* img) {
  ImageGeometry g;
  const auto size = img->GetBufferedRegion().GetSize();
  for (int a = 0; a < 3; ++a) {
    g.size[a] = static_cast<int64_t>(size[a]);
    g.origin[a] = img->GetOrigin()[a];
    g.spacing[a] = img->GetSpacing()[a];
    for (int b = 0; b < 3; ++b) g.direction(a, b) = img->GetDirection()(a, b);
  }
  return g;
}

/// Copies an ITK image (any scalar pixel type convertible to T) into an arbor::Image<T>.
template <class T, class ItkImageT>
Image<T> from_itk(const ItkImageT* img) {
  Image<T> out;
  out.geometry = geometry_of(img);
  const int64_t n = out.geometry.num_voxels();
  out.voxels.resize(static_cast<size_t>(n));
  const auto* p = img->GetBufferPointer();
  for (int64_t i = 0; i < n; ++i) out.voxels[i] = static_cast<T>(p[i]);
  return out;
}

}  // namespace arbor::detail
