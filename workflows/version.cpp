#include "workflows/version.h"
namespace arbor {
std::string version() { return ARBOR_VERSION; }
}  // namespace arbor
