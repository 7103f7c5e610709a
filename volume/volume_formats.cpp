#include "volume/volume_formats.h"

#include <algorithm>
#include <cctype>

#include "core/errors.h"

namespace arbor {

std::string volume_format_name(VolumeFormat f) {
  switch (f) {
    case VolumeFormat::vtu:
      return "vtu";
    case VolumeFormat::msh:
      return "msh";
    case VolumeFormat::simvascular:
      return "simvascular";
    case VolumeFormat::openfoam:
      return "openfoam";
  }
  return "?";
}

std::vector<VolumeFormat> parse_volume_formats(const std::string& csv) {
  static const VolumeFormat all[] = {VolumeFormat::vtu, VolumeFormat::msh,
                                     VolumeFormat::simvascular, VolumeFormat::openfoam};
  std::vector<VolumeFormat> out;
  size_t start = 0;
  while (true) {
    const size_t comma = csv.find(',', start);
    std::string name =
        csv.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t b = name.find_first_not_of(" \t");
    const size_t e = name.find_last_not_of(" \t");
    name = b == std::string::npos ? "" : name.substr(b, e - b + 1);
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (name.empty())
      throw InvalidInput("formats: empty format name in '" + csv +
                         "' (known: vtu, msh, simvascular, openfoam)");
    bool known = false;
    for (VolumeFormat f : all)
      if (name == volume_format_name(f)) {
        known = true;
        if (std::find(out.begin(), out.end(), f) == out.end()) out.push_back(f);
      }
    if (!known)
      throw InvalidInput("formats: unknown volume format '" + name +
                         "' (known: vtu, msh, simvascular, openfoam)");
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace arbor
