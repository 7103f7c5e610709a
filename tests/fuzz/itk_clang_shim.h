// Fuzz build only (clang): Debian's ITK 5.2 ships an itk_compiler_detection.h generated for
// GCC alone, which stops any other compiler with "#error Unsupported compiler". Forced in
// front of the segmentation sources (tests/fuzz/CMakeLists.txt), this reads that header
// once with clang presenting itself as the GCC 12 the library was built with; its include
// guard then keeps the ITK headers from reading it again. Only feature macros
// (ITK_COMPILER_CXX_*) come from it, and clang 14 has every C++17 feature GCC 12 has.
#pragma once
#if defined(__clang__) && defined(__cplusplus)
#pragma push_macro("__clang__")
#pragma push_macro("__GNUC__")
#pragma push_macro("__GNUC_MINOR__")
#undef __clang__
#undef __GNUC__
#undef __GNUC_MINOR__
#define __GNUC__ 12
#define __GNUC_MINOR__ 2
#include <itk_compiler_detection.h>
#pragma pop_macro("__GNUC_MINOR__")
#pragma pop_macro("__GNUC__")
#pragma pop_macro("__clang__")
#endif
