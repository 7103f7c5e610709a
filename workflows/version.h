#pragma once
#include <string>
namespace arbor {
/// The arbormesh version ("0.1.0"), from the CMake project.
std::string version();
}  // namespace arbor
