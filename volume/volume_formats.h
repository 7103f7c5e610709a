// The volume-mesh output formats the CLI's --formats option names.
#pragma once

#include <string>
#include <vector>

namespace arbor {

enum class VolumeFormat { vtu, msh, simvascular, openfoam };

/// Parses a comma-separated list such as "vtu,msh,simvascular,openfoam" (spaces around names
/// ignored, case-insensitive, repeats kept once, order of first mention). Throws
/// InvalidInput "formats: unknown volume format 'x' (known: vtu, msh, simvascular, openfoam)", or
/// for an empty list or an empty name. O(length).
std::vector<VolumeFormat> parse_volume_formats(const std::string& csv);

/// "vtu", "msh", "simvascular" or "openfoam".
std::string volume_format_name(VolumeFormat f);

}  // namespace arbor
