// The coordinate frame of the files arbormesh writes (DESIGN.md §7).
//
// ITK reads images into LPS physical millimetres, and every stage works in that frame.
// 3D Slicer displays RAS but reads model files (VTK, STL, OBJ without a coordinate
// system header) as LPS by default and converts them, so LPS files open in place there.
// Users who need RAS coordinates in the files (other tools) ask for surface.frame: ras,
// which negates x and y of every output coordinate.
#pragma once

#include <string>
#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

enum class Frame { lps, ras };

/// "lps" or "ras", case-insensitive; InvalidInput "surface.frame: ..." otherwise.
Frame parse_frame(const std::string& text);

/// "LPS" or "RAS": the value of the "Frame" field data array and of report.json "frame".
const char* frame_name(Frame f);

/// Converts points from one frame to the other (RAS = LPS with x and y negated, a
/// rotation by 180° about z, so triangle orientation is kept). O(P).
void convert_frame(std::vector<Vec3>& points, Frame from, Frame to);

/// The frame write_surface names in the "Frame" field data of .vtp and .vtk files.
/// Process-wide, LPS unless set (the workflow runner sets surface.frame for a run).
Frame output_frame();
void set_output_frame(Frame f);

/// Sets the output frame for its lifetime and restores the previous one after.
class ScopedOutputFrame {
 public:
  explicit ScopedOutputFrame(Frame f) : saved_(output_frame()) { set_output_frame(f); }
  ~ScopedOutputFrame() { set_output_frame(saved_); }
  ScopedOutputFrame(const ScopedOutputFrame&) = delete;
  ScopedOutputFrame& operator=(const ScopedOutputFrame&) = delete;

 private:
  Frame saved_;
};

/// The "Frame" field data of a .vtp or .vtk surface file; LPS when the file has none or
/// is of another format. Throws IoError when a .vtp/.vtk file cannot be read.
Frame read_surface_frame(const std::string& path);

}  // namespace arbor
