# arbor::segmentation: image reading/writing (NIfTI, NRRD, MetaImage, DICOM series) and
# threshold segmentation, on ITK. ITK stays private: the public headers use core/image.h.
find_package(ITK 5 REQUIRED COMPONENTS
  ITKCommon
  ITKIOImageBase
  ITKIONIFTI
  ITKIONRRD
  ITKIOMeta
  ITKIOGDCM
  ITKThresholding
  ITKRegionGrowing
  ITKConnectedComponents
  ITKLabelMap)

# The image IO classes are chosen explicitly by extension in image_io.cpp (no reliance on
# the IO factory registry), so ITK_USE_FILE and its generated factory headers are not needed.
add_library(arbor_segmentation STATIC image_io.cpp segment.cpp)
add_library(arbor::segmentation ALIAS arbor_segmentation)
find_package(ZLIB REQUIRED)  # the NIfTI header check reads .nii.gz headers
target_link_libraries(arbor_segmentation PUBLIC arbor::core PRIVATE ${ITK_LIBRARIES} ZLIB::ZLIB)
target_include_directories(arbor_segmentation SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
# ITK 5.2 from Debian bundles Eigen 3.3 ("itkeigen/Eigen/...") while arbor::core uses the
# system Eigen 3.4; both in one translation unit do not compile (and would break the ODR).
# This makes ITK's headers use the system Eigen too.
target_compile_definitions(arbor_segmentation PRIVATE ITK_USE_SYSTEM_EIGEN)
target_compile_options(arbor_segmentation PRIVATE -Wall -Wextra)
