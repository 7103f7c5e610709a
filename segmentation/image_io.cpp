#include "segmentation/image_io.h"

#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImageFileReader.h>
#include <itkImageFileWriter.h>
#include <itkImageSeriesReader.h>
#include <itkMetaDataObject.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/isolate.h"
#include "core/log.h"
#include "segmentation/itk_bridge.h"

namespace fs = std::filesystem;

namespace arbor {
namespace {

using FloatItk = detail::ItkImage3<float>;
using MaskItk = detail::ItkImage3<uint8_t>;

// The IO object is chosen from the extension instead of ITK's factory registry: the
// registry depends on generated registration headers and static-library link order, and
// an explicit choice also gives a clear "unsupported extension" message.
itk::ImageIOBase::Pointer io_for_extension(const std::string& ext, bool for_writing) {
  if (ext == ".nii" || ext == ".nii.gz") return itk::NiftiImageIO::New().GetPointer();
  if (ext == ".nrrd" || (!for_writing && ext == ".nhdr"))
    return itk::NrrdImageIO::New().GetPointer();
  if (ext == ".mha" || (!for_writing && ext == ".mhd")) return itk::MetaImageIO::New().GetPointer();
  if (!for_writing && ext == ".dcm") return itk::GDCMImageIO::New().GetPointer();
  return nullptr;
}

// ITK descriptions may span lines; the CLI prints one line per error.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// An ITK exception description as one line without ITK's "itk::ERROR: Class(0x55…): "
// prefix (an address: messages must not change from run to run). A NRRD error keeps only
// teem's innermost "[nrrd] function: what" cause.
std::string clean_itk(const std::string& description) {
  std::string s = one_line(description);
  for (const char* tag : {"itk::ERROR: ", "ITK ERROR: "}) {
    const size_t at = s.find(tag);
    if (at == std::string::npos) continue;
    const size_t close = s.find("): ", at);
    if (close != std::string::npos && s.find("(0x", at) < close) s.erase(at, close + 3 - at);
  }
  const size_t nrrd = s.rfind("[nrrd] ");
  if (nrrd != std::string::npos) {
    std::string cause = s.substr(nrrd + 7);
    const size_t colon = cause.find(": ");
    if (colon != std::string::npos && cause.find(' ') > colon) cause = cause.substr(colon + 2);
    s = "NRRD: " + cause;
  }
  return s;
}

// MetaIO (MetaImage) reports header problems on std::cerr only; capture them during a
// read so they become the error message instead of stray lines on the terminal.
class CerrCapture {
 public:
  CerrCapture() : saved_(std::cerr.rdbuf(text_.rdbuf())) {}
  ~CerrCapture() { std::cerr.rdbuf(saved_); }
  std::string first_line() const {
    std::istringstream in(text_.str());
    std::string line;
    while (std::getline(in, line))
      if (!line.empty()) return line;
    return "";
  }

 private:
  std::ostringstream text_;
  std::streambuf* saved_;
};

std::string ext_or_none(const std::string& ext) {
  return ext.empty() ? "(none)" : "\"" + ext + "\"";
}

GrayImage read_dicom_folder(const std::string& dir, const std::string& series_uid) {
  auto names = itk::GDCMSeriesFileNames::New();
  names->SetUseSeriesDetails(false);
  names->SetDirectory(dir);
  const std::vector<std::string> uids = names->GetSeriesUIDs();
  if (uids.empty())
    throw IoError("read_image: " + dir +
                  ": the folder holds no DICOM series (no readable DICOM image file)");
  std::string chosen;
  std::vector<std::string> files;
  if (!series_uid.empty()) {
    if (std::find(uids.begin(), uids.end(), series_uid) == uids.end()) {
      std::string list;
      for (const auto& u : uids) list += (list.empty() ? "" : ", ") + u;
      throw IoError("read_image: " + dir + ": no DICOM series with uid " + series_uid +
                    " (the folder holds " + list + ")");
    }
    chosen = series_uid;
    files = names->GetFileNames(chosen);
  } else {
    // The series with the most slices; ties go to the first uid in GDCM's order.
    for (const auto& u : uids) {
      std::vector<std::string> f = names->GetFileNames(u);
      if (f.size() > files.size()) chosen = u, files = std::move(f);
    }
  }
  if (files.empty())
    throw IoError("read_image: " + dir + ": DICOM series " + chosen + " has no file");
  auto io = itk::GDCMImageIO::New();
  auto reader = itk::ImageSeriesReader<FloatItk>::New();
  reader->SetImageIO(io);
  reader->SetFileNames(files);
  reader->MetaDataDictionaryArrayUpdateOff();
  try {
    reader->Update();
  } catch (const itk::ExceptionObject& e) {
    throw IoError("read_image: " + dir + ": cannot read DICOM series " + chosen + ": " +
                  clean_itk(e.GetDescription()));
  }
  log_detail("read_image: " + dir + ": DICOM series " + chosen + ", " +
             std::to_string(files.size()) + " slices (" + std::to_string(uids.size()) +
             " series in the folder)");
  return detail::from_itk<float>(reader->GetOutput());
}

template <class ItkImageT>
void write_itk(const ItkImageT* img, const std::string& path, const char* who) {
  const std::string ext = path_extension(path);
  itk::ImageIOBase::Pointer io = io_for_extension(ext, true);
  if (!io)
    throw IoError(std::string(who) + ": " + path + ": unsupported extension " + ext_or_none(ext) +
                  " (use .nii, .nii.gz, .nrrd or .mha)");
  AtomicOutput out(path);
  auto writer = itk::ImageFileWriter<ItkImageT>::New();
  writer->SetImageIO(io);
  writer->SetInput(img);
  writer->SetFileName(out.temp_path());
  writer->SetUseCompression(ext != ".nii");
  try {
    writer->Update();
  } catch (const itk::ExceptionObject& e) {
    throw IoError(std::string(who) + ": " + path +
                  ": cannot write: " + clean_itk(e.GetDescription()));
  }
  out.commit();
}

template <class T>
void check_voxels(const Image<T>& img, const char* who, const std::string& path) {
  const auto& s = img.geometry.size;
  if (s[0] <= 0 || s[1] <= 0 || s[2] <= 0)
    throw InvalidInput(std::string(who) + ": " + path + ": empty image size " +
                       std::to_string(s[0]) + "x" + std::to_string(s[1]) + "x" +
                       std::to_string(s[2]));
  if (static_cast<int64_t>(img.voxels.size()) != img.geometry.num_voxels())
    throw InvalidInput(std::string(who) + ": " + path + ": " + std::to_string(img.voxels.size()) +
                       " voxels for a geometry of " + std::to_string(img.geometry.num_voxels()));
}

// A DICOM decimal string holds at most 16 characters.
std::string decimal_string(double v) {
  char buf[64];
  for (int prec = 15; prec > 1; --prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strlen(buf) <= 16) return buf;
  }
  std::snprintf(buf, sizeof buf, "%.1g", v);
  return buf;
}

// ITK's MetaImage reader only prints a message for a truncated uncompressed data block;
// check that the data file is at least as long as the pixel data.
void check_meta_image_data(itk::ImageIOBase* io, const std::string& path) {
  // Same for an uncompressed NIfTI file (the nifti library reads short without failing).
  if (path_extension(path) == ".nii") {
    std::error_code ec;
    const auto bytes = fs::file_size(path, ec);
    const auto need = static_cast<std::uintmax_t>(io->GetImageSizeInBytes()) + 348;
    if (!ec && bytes < need)
      throw IoError("read_image: " + path + ": cannot read: truncated data (" +
                    std::to_string(bytes) + " bytes, header and pixels need at least " +
                    std::to_string(need) + ")");
    return;
  }
  auto* meta_io = dynamic_cast<itk::MetaImageIO*>(io);
  if (meta_io == nullptr) return;
  MetaImage* meta = meta_io->GetMetaImagePointer();
  if (meta == nullptr || meta->CompressedData()) return;
  std::string data = meta->ElementDataFileName();
  if (data == "LOCAL" || data == "Local" || data == "local") {
    data = path;
  } else if (data.find('%') != std::string::npos || data.rfind("LIST", 0) == 0) {
    return;  // slice lists: left to ITK
  } else if (fs::path(data).is_relative()) {
    data = (fs::path(path).parent_path() / data).string();
  }
  std::error_code ec;
  const auto bytes = fs::file_size(data, ec);
  const auto need = static_cast<std::uintmax_t>(io->GetImageSizeInBytes());
  if (ec) throw IoError("read_image: " + path + ": its data file " + data + " cannot be read");
  if (bytes < need)
    throw IoError("read_image: " + path + ": cannot read: truncated data (" +
                  std::to_string(bytes) + " bytes in " + data + ", the header announces " +
                  std::to_string(need) + " bytes of pixels)");
}

// True when the pixels follow the header in `path` itself (not in a detached data file).
bool data_in_same_file(itk::ImageIOBase* io, const std::string& path) {
  const std::string ext = path_extension(path);
  if (ext == ".nii" || ext == ".nii.gz") return true;
  if (ext == ".mha") {
    auto* meta_io = dynamic_cast<itk::MetaImageIO*>(io);
    MetaImage* meta = meta_io ? meta_io->GetMetaImagePointer() : nullptr;
    if (meta == nullptr) return false;
    const std::string data = meta->ElementDataFileName();
    return data == "LOCAL" || data == "Local" || data == "local";
  }
  if (ext == ".nrrd") {
    // A .nrrd header may still name a detached data file ("data file:" / "datafile:").
    std::ifstream in(path, std::ios::binary);
    std::string line;
    for (int n = 0; n < 4096 && std::getline(in, line); ++n) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) return true;  // the blank line ends the header: data follows
      if (line.rfind("data file:", 0) == 0 || line.rfind("datafile:", 0) == 0) return false;
    }
    return false;
  }
  return false;
}

// ITK's NIfTI reader hands the header's orientation to vnl's SVD, which abort()s the
// process on a NaN or infinity (found by tests/fuzz/image_reader_fuzz.cpp). So the floats
// of a NIfTI-1 header that ITK turns into spacing and orientation (pixdim, quatern_b..d,
// qoffset, srow) are checked first. (.nii.gz: the header is the first 348 bytes of the
// gzip stream.)
void check_nifti_header(const std::string& path) {
  unsigned char h[348];
  int got = 0;
  if (path_extension(path) == ".nii.gz") {
    gzFile gz = gzopen(path.c_str(), "rb");
    if (gz == nullptr) return;
    got = gzread(gz, h, sizeof h);
    gzclose(gz);
  } else {
    std::ifstream in(path, std::ios::binary);
    in.read(reinterpret_cast<char*>(h), sizeof h);
    got = static_cast<int>(in.gcount());
  }
  if (got != static_cast<int>(sizeof h)) return;  // too short: ITK's own checks report it
  int32_t size = 0;
  std::memcpy(&size, h, 4);
  const bool swap = size != 348;
  if (swap && size != static_cast<int32_t>(0x5C010000)) return;  // not NIfTI-1: left to ITK
  auto float_at = [&](int offset) {
    unsigned char b[4];
    std::memcpy(b, h + offset, 4);
    if (swap) std::reverse(b, b + 4);
    float f;
    std::memcpy(&f, b, 4);
    return f;
  };
  const std::pair<int, int> ranges[] = {
      {76, 8}, {256, 6}, {280, 12}};  // pixdim, quatern+qoffset, srow
  for (const auto& [offset, n] : ranges)
    for (int k = 0; k < n; ++k)
      if (!std::isfinite(float_at(offset + 4 * k)))
        throw IoError("read_image: " + path + ": the NIfTI header holds a non-finite value (" +
                      (offset == 76    ? "pixdim"
                       : offset == 256 ? "quatern/qoffset"
                                       : "srow") +
                      ")");
}

// A corrupt header can announce any size; refuse what no file of this size can hold
// before ITK allocates it. Deflate (gzip, zlib: the compression NIfTI, NRRD and MetaImage
// use) expands at most 1032:1, so S bytes of attached data hold at most about 1032·S
// bytes of pixels, compressed or not.
void check_announced_size(itk::ImageIOBase* io, const std::string& path) {
  const uint64_t voxels = io->GetImageSizeInPixels();
  if (voxels > (uint64_t(1) << 31))
    throw IoError("read_image: " + path + ": the header announces " + std::to_string(voxels) +
                  " voxels, more than arbormesh reads (2^31)");
  if (!data_in_same_file(io, path)) return;
  std::error_code ec;
  const uint64_t bytes = fs::file_size(path, ec);
  const uint64_t need = io->GetImageSizeInBytes();
  if (!ec && need / 1100 > bytes)
    throw IoError("read_image: " + path + ": cannot read: the header announces " +
                  std::to_string(need) + " bytes of pixels, more than a file of " +
                  std::to_string(bytes) + " bytes can hold");
}

// A GrayImage as bytes (size, origin, spacing, direction, voxels) for the pipe from the
// reader process.
std::string serialize(const GrayImage& img) {
  std::string out;
  auto put = [&](const void* p, size_t n) {
    if (n > 0) out.append(static_cast<const char*>(p), n);
  };
  const ImageGeometry& g = img.geometry;
  put(g.size.data(), sizeof(int64_t) * 3);
  put(g.origin.data(), sizeof(double) * 3);
  put(g.spacing.data(), sizeof(double) * 3);
  put(g.direction.data(), sizeof(double) * 9);
  const uint64_t n = img.voxels.size();
  put(&n, sizeof n);
  put(img.voxels.data(), n * sizeof(float));
  return out;
}

GrayImage deserialize(const std::string& in) {
  GrayImage img;
  size_t at = 0;
  auto get = [&](void* p, size_t n) {
    if (n > 0) std::memcpy(p, in.data() + at, n);
    at += n;
  };
  ImageGeometry& g = img.geometry;
  get(g.size.data(), sizeof(int64_t) * 3);
  get(g.origin.data(), sizeof(double) * 3);
  get(g.spacing.data(), sizeof(double) * 3);
  get(g.direction.data(), sizeof(double) * 9);
  uint64_t n = 0;
  get(&n, sizeof n);
  img.voxels.resize(n);
  get(img.voxels.data(), n * sizeof(float));
  return img;
}

}  // namespace

namespace {

// read_image's work; with `header_only`, the geometry without the voxels (a file only).
GrayImage read_file_or_folder(const std::string& path, const std::string& series_uid,
                              bool header_only) {
  // Failures are reported as exceptions; ITK's warning printouts would only add noise
  // on stderr ("No Series were found", …).
  itk::Object::GlobalWarningDisplayOff();
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw IoError("read_image: " + path + ": no such file or folder");
  if (fs::is_directory(st)) return read_dicom_folder(path, series_uid);
  if (fs::is_regular_file(st) && fs::file_size(path, ec) == 0 && !ec)
    throw IoError("read_image: " + path + ": the file is empty (0 bytes)");

  const std::string ext = path_extension(path);
  itk::ImageIOBase::Pointer io = io_for_extension(ext, false);
  if (!io && ext.empty()) {
    // DICOM files often have no extension.
    auto dicom = itk::GDCMImageIO::New();
    if (dicom->CanReadFile(path.c_str())) io = dicom.GetPointer();
  }
  if (!io)
    throw IoError("read_image: " + path + ": unsupported extension " + ext_or_none(ext) +
                  " (use .nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd, .dcm or a DICOM folder)");
  if (ext == ".nii" || ext == ".nii.gz") check_nifti_header(path);
  // ITK's readers abort() or overrun buffers on some corrupt files (vnl's SVD on a
  // NIfTI orientation that becomes non-finite, MetaIO's element reader: found by
  // tests/fuzz/), so the file is read in a child process (core/isolate.h) and the image
  // comes back through a pipe.
  const std::string raw = run_isolated(
      [&] {
        CerrCapture capture;  // from here on MetaIO's complaints become the message
        if (!io->CanReadFile(path.c_str()))
          throw IoError("read_image: " + path + ": not a readable " + io->GetNameOfClass() +
                        " file (corrupt or of another format)");
        auto reader = itk::ImageFileReader<FloatItk>::New();
        reader->SetImageIO(io);
        reader->SetFileName(path);
        try {
          reader->UpdateOutputInformation();
          check_announced_size(io.GetPointer(), path);
          if (header_only) {
            GrayImage header;
            const auto* out = reader->GetOutput();
            const auto size = out->GetLargestPossibleRegion().GetSize();
            for (int a = 0; a < 3; ++a) {
              header.geometry.size[a] = static_cast<int64_t>(size[a]);
              header.geometry.origin[a] = out->GetOrigin()[a];
              header.geometry.spacing[a] = out->GetSpacing()[a];
              for (int b = 0; b < 3; ++b)
                header.geometry.direction(a, b) = out->GetDirection()(a, b);
            }
            return serialize(header);
          }
          check_meta_image_data(io.GetPointer(), path);
          reader->Update();
        } catch (const itk::ExceptionObject& e) {
          const std::string said = capture.first_line();
          throw IoError("read_image: " + path + ": cannot read: " +
                        (said.empty() ? clean_itk(e.GetDescription()) : one_line(said)));
        } catch (const std::bad_alloc&) {
          throw StageError("read_image: " + path + ": out of memory for " +
                           std::to_string(io->GetImageSizeInPixels()) + " voxels");
        }
        return serialize(detail::from_itk<float>(reader->GetOutput()));
      },
      "read_image: " + path);
  GrayImage img = deserialize(raw);
  if (img.geometry.num_voxels() == 0)
    throw IoError("read_image: " + path + ": the image holds no voxel");
  return img;
}

}  // namespace

GrayImage read_image(const std::string& path, const std::string& series_uid) {
  return read_file_or_folder(path, series_uid, false);
}

ImageGeometry read_image_geometry(const std::string& path) {
  return read_file_or_folder(path, "", true).geometry;
}

MaskImage read_mask(const std::string& path) {
  const GrayImage img = read_image(path);
  MaskImage mask;
  mask.geometry = img.geometry;
  mask.voxels.resize(img.voxels.size());
  for (size_t i = 0; i < img.voxels.size(); ++i) mask.voxels[i] = img.voxels[i] != 0.0f ? 1 : 0;
  return mask;
}

void write_mask(const MaskImage& mask, const std::string& path) {
  check_voxels(mask, "write_mask", path);
  auto img = detail::to_itk(mask);
  write_itk<MaskItk>(img.GetPointer(), path, "write_mask");
}

void write_image(const GrayImage& image, const std::string& path) {
  check_voxels(image, "write_image", path);
  auto img = detail::to_itk(image);
  write_itk<FloatItk>(img.GetPointer(), path, "write_image");
}

void write_dicom_series(const GrayImage& image, const std::string& dir, double rescale_slope) {
  check_voxels(image, "write_dicom_series", dir);
  if (!(rescale_slope > 0.0) || !std::isfinite(rescale_slope))
    throw InvalidInput("write_dicom_series: " + dir + ": rescale slope " +
                       decimal_string(rescale_slope) + " must be positive");
  const Eigen::Matrix3d& d = image.geometry.direction;
  if ((d.transpose() * d - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6)
    throw InvalidInput("write_dicom_series: " + dir + ": the image direction is not orthonormal");
  for (size_t i = 0; i < image.voxels.size(); ++i) {
    const double q = std::round(image.voxels[i] / rescale_slope);
    if (!(q >= -32768.0 && q <= 32767.0)) {
      const int64_t nx = image.geometry.size[0], ny = image.geometry.size[1];
      const int64_t ii = static_cast<int64_t>(i);
      throw InvalidInput("write_dicom_series: " + dir + ": voxel (" + std::to_string(ii % nx) +
                         ", " + std::to_string((ii / nx) % ny) + ", " +
                         std::to_string(ii / (nx * ny)) + ") value " +
                         decimal_string(image.voxels[i]) +
                         " does not fit int16 with rescale slope " + decimal_string(rescale_slope));
    }
  }
  ensure_directory(dir);

  const ImageGeometry& g = image.geometry;
  const int64_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
  // One IO object for all slices: it generates the Study/Series/FrameOfReference UIDs once
  // and a new SOPInstanceUID per file.
  auto io = itk::GDCMImageIO::New();
  io->KeepOriginalUIDOff();
  auto writer = itk::ImageFileWriter<FloatItk>::New();
  writer->SetImageIO(io);
  writer->SetUseCompression(false);
  for (int64_t k = 0; k < nz; ++k) {
    GrayImage slice;
    slice.geometry = g;
    slice.geometry.size[2] = 1;
    slice.geometry.origin = g.to_world(Eigen::Vector3d(0, 0, static_cast<double>(k)));
    slice.voxels.resize(static_cast<size_t>(nx * ny));
    for (int64_t i = 0; i < nx * ny; ++i) {
      // Stored value round(v / slope); giving GDCM the exact multiple keeps its inverse
      // rescale from truncating in the wrong direction.
      const double q =
          std::round(image.voxels[static_cast<size_t>(k * nx * ny + i)] / rescale_slope);
      slice.voxels[static_cast<size_t>(i)] =
          static_cast<float>(q * rescale_slope + (q >= 0 ? 1e-2 : -1e-2) * rescale_slope);
    }
    auto img = detail::to_itk(slice);
    itk::MetaDataDictionary& dict = img->GetMetaDataDictionary();
    auto put = [&dict](const char* tag, const std::string& v) {
      itk::EncapsulateMetaData<std::string>(dict, tag, v);
    };
    put("0008|0060", "CT");
    put("0008|0016", "1.2.840.10008.5.1.4.1.1.2");  // CT Image Storage
    put("0008|103e", "arbormesh");
    put("0010|0010", "arbormesh^phantom");
    put("0010|0020", "arbormesh");
    put("0020|0011", "1");
    put("0020|0013", std::to_string(k + 1));
    put("0028|0004", "MONOCHROME2");
    put("0028|0100", "16");
    put("0028|0101", "16");
    put("0028|0102", "15");
    put("0028|0103", "1");
    put("0028|1052", "0");
    put("0028|1053", decimal_string(rescale_slope));
    put("0018|0050", decimal_string(g.spacing[2]));
    put("0018|0088", decimal_string(g.spacing[2]));
    const Eigen::Vector3d o = slice.geometry.origin;
    put("0020|0032",
        decimal_string(o[0]) + "\\" + decimal_string(o[1]) + "\\" + decimal_string(o[2]));
    put("0020|0037", decimal_string(d(0, 0)) + "\\" + decimal_string(d(1, 0)) + "\\" +
                         decimal_string(d(2, 0)) + "\\" + decimal_string(d(0, 1)) + "\\" +
                         decimal_string(d(1, 1)) + "\\" + decimal_string(d(2, 1)));
    char name[32];
    std::snprintf(name, sizeof name, "IM_%04lld.dcm", static_cast<long long>(k + 1));
    const std::string path = (fs::path(dir) / name).string();
    AtomicOutput out(path);
    writer->SetInput(img);
    writer->SetFileName(out.temp_path());
    try {
      writer->Update();
    } catch (const itk::ExceptionObject& e) {
      throw IoError("write_dicom_series: " + path +
                    ": cannot write: " + clean_itk(e.GetDescription()));
    }
    out.commit();
  }
}

}  // namespace arbor
