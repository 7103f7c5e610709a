#include "core/format.h"

#include <sstream>

namespace arbor {

std::string format_point(const Vec3& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

}  // namespace arbor
