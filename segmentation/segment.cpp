#include "segmentation/segment.h"

#include <itkBinaryFillholeImageFilter.h>
#include <itkBinaryThresholdImageFilter.h>
#include <itkConnectedComponentImageFilter.h>
#include <itkConnectedThresholdImageFilter.h>
#include <itkOtsuThresholdImageFilter.h>
#include <itkRelabelComponentImageFilter.h>

#include <Eigen/LU>  // ImageGeometry::to_index uses inverse()
#include <cmath>
#include <cstdio>
#include <string>

#include "core/errors.h"
#include "core/log.h"
#include "segmentation/itk_bridge.h"

namespace arbor {
namespace {

using FloatItk = detail::ItkImage3<float>;
using MaskItk = detail::ItkImage3<uint8_t>;
using LabelItk = detail::ItkImage3<uint32_t>;

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string point_str(const Eigen::Vector3d& p) {
  return "(" + num(p[0]) + ", " + num(p[1]) + ", " + num(p[2]) + ")";
}

int64_t count_nonzero(const MaskItk* m) {
  const size_t n = m->GetBufferedRegion().GetNumberOfPixels();
  const uint8_t* p = m->GetBufferPointer();
  int64_t c = 0;
  for (size_t i = 0; i < n; ++i) c += p[i] != 0;
  return c;
}

}  // namespace

SegmentResult segment(const GrayImage& image, const SegmentParams& params) {
  // The stage runner logs the stage line; here only a detail line (--verbose).
  Stopwatch clock;
  const ImageGeometry& g = image.geometry;
  if (g.num_voxels() <= 0 || static_cast<int64_t>(image.voxels.size()) != g.num_voxels())
    throw InvalidInput("segment: the image is empty or its voxels (" +
                       std::to_string(image.voxels.size()) + ") do not match its size " +
                       std::to_string(g.size[0]) + "x" + std::to_string(g.size[1]) + "x" +
                       std::to_string(g.size[2]));
  if ((params.lower && !std::isfinite(*params.lower)) ||
      (params.upper && !std::isfinite(*params.upper)))
    throw InvalidInput("segment: threshold bounds must be finite numbers");
  if (params.lower && params.upper && *params.lower > *params.upper)
    throw InvalidInput("segment: lower threshold " + num(*params.lower) +
                       " is above upper threshold " + num(*params.upper));

  float vmin = image.voxels[0], vmax = image.voxels[0];
  for (float v : image.voxels) vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  const std::string range = "the image range [" + num(vmin) + ", " + num(vmax) + "]";

  SegmentResult res;
  auto input = detail::to_itk(image);
  try {
    if (!params.lower && !params.upper) {
      auto otsu = itk::OtsuThresholdImageFilter<FloatItk, MaskItk>::New();
      otsu->SetInput(input);
      otsu->SetNumberOfHistogramBins(256);
      otsu->Update();
      res.lower = otsu->GetThreshold();
      res.upper = vmax;
      res.otsu = true;
    } else {
      res.lower = params.lower ? *params.lower : static_cast<double>(vmin);
      res.upper = params.upper ? *params.upper : static_cast<double>(vmax);
    }
  } catch (const itk::ExceptionObject& e) {
    throw StageError(std::string("segment: Otsu threshold failed: ") + e.GetDescription());
  }
  const std::string window = "[" + num(res.lower) + ", " + num(res.upper) + "]";
  const auto lower_f = static_cast<float>(res.lower), upper_f = static_cast<float>(res.upper);

  // Seeds: nearest voxel, inside the image, value inside the window.
  std::vector<FloatItk::IndexType> seed_index;
  for (size_t s = 0; s < params.seeds.size(); ++s) {
    const Eigen::Vector3d& p = params.seeds[s];
    const Eigen::Vector3d c = g.to_index(p);
    FloatItk::IndexType idx;
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      const double r = std::round(c[a]);
      inside = inside && std::isfinite(r) && r >= 0 && r < static_cast<double>(g.size[a]);
      idx[a] = std::isfinite(r) ? static_cast<itk::IndexValueType>(r) : 0;
    }
    const std::string idx_str = "(" + std::to_string(idx[0]) + ", " + std::to_string(idx[1]) +
                                ", " + std::to_string(idx[2]) + ")";
    if (!inside)
      throw InvalidInput("segment: seed " + std::to_string(s) + " at " + point_str(p) +
                         " lies outside the image (voxel index " + idx_str + ", size " +
                         std::to_string(g.size[0]) + "x" + std::to_string(g.size[1]) + "x" +
                         std::to_string(g.size[2]) + ")");
    const float v = image.at(idx[0], idx[1], idx[2]);
    if (!(v >= lower_f && v <= upper_f))
      throw InvalidInput("segment: seed " + std::to_string(s) + " at " + point_str(p) +
                         " (voxel index " + idx_str + ") has value " + num(v) +
                         " outside the threshold " + window);
    seed_index.push_back(idx);
  }

  MaskItk::Pointer mask;
  try {
    if (!seed_index.empty()) {
      auto ct = itk::ConnectedThresholdImageFilter<FloatItk, MaskItk>::New();
      ct->SetInput(input);
      ct->SetLower(lower_f);
      ct->SetUpper(upper_f);
      ct->SetReplaceValue(1);
      ct->SetConnectivity(itk::ConnectedThresholdImageFilter<FloatItk, MaskItk>::FaceConnectivity);
      for (const auto& idx : seed_index) ct->AddSeed(idx);
      ct->Update();
      mask = ct->GetOutput();
    } else {
      auto th = itk::BinaryThresholdImageFilter<FloatItk, MaskItk>::New();
      th->SetInput(input);
      th->SetLowerThreshold(lower_f);
      th->SetUpperThreshold(upper_f);
      th->SetInsideValue(1);
      th->SetOutsideValue(0);
      th->Update();
      mask = th->GetOutput();
    }
    mask->DisconnectPipeline();
    input = nullptr;
    if (count_nonzero(mask) == 0)
      throw StageError("segment: threshold " + window + " selects no voxel of " + range);

    if (seed_index.empty() && params.largest_component) {
      auto cc = itk::ConnectedComponentImageFilter<MaskItk, LabelItk>::New();
      cc->SetInput(mask);
      cc->SetFullyConnected(false);
      auto relabel = itk::RelabelComponentImageFilter<LabelItk, LabelItk>::New();
      relabel->SetInput(cc->GetOutput());
      relabel->SortByObjectSizeOn();
      relabel->Update();
      const LabelItk* labels = relabel->GetOutput();
      const size_t n = labels->GetBufferedRegion().GetNumberOfPixels();
      const uint32_t* lp = labels->GetBufferPointer();
      uint8_t* mp = mask->GetBufferPointer();
      for (size_t i = 0; i < n; ++i) mp[i] = lp[i] == 1 ? 1 : 0;
      log_detail("segment: " + std::to_string(relabel->GetNumberOfObjects()) +
                 " components, kept the largest (" +
                 std::to_string(relabel->GetSizeOfObjectsInPixels().empty()
                                    ? 0
                                    : relabel->GetSizeOfObjectsInPixels()[0]) +
                 " voxels)");
    }
    if (params.fill_holes) {
      auto fill = itk::BinaryFillholeImageFilter<MaskItk>::New();
      fill->SetInput(mask);
      fill->SetForegroundValue(1);
      fill->SetFullyConnected(false);
      fill->Update();
      mask = fill->GetOutput();
      mask->DisconnectPipeline();
    }
  } catch (const itk::ExceptionObject& e) {
    throw StageError(std::string("segment: ITK filter failed: ") + e.GetDescription());
  }
  res.mask = detail::from_itk<uint8_t>(mask.GetPointer());
  res.mask.geometry = g;  // bit-identical geometry to the input
  for (uint8_t v : res.mask.voxels) res.voxels += v;
  log_detail("segment: threshold " + window + (res.otsu ? " (Otsu)" : "") + ", " +
             std::to_string(res.voxels) + " voxels in " + num(clock.seconds()) + " s");
  return res;
}

}  // namespace arbor
