// Text pieces shared by error and log messages.
#pragma once

#include <string>

#include "core/tri_mesh.h"

namespace arbor {

/// "(x, y, z)" with the stream's default formatting (6 significant digits).
std::string format_point(const Vec3& p);

}  // namespace arbor
