# FindTetGen
# ----------
# Finds the TetGen 1.5 library (Debian/Ubuntu: libtet1.5-dev, /usr/include/tetgen.h and
# libtet.so) and defines the imported target TetGen::TetGen.
#
# Debian builds libtet with -DTETLIBRARY (tetgen 1.5.0-3, bug #737653): terminatetetgen()
# then throws an int instead of calling exit(), and the tetrahedralize(char*, ...) overload
# exists. The header only declares those when TETLIBRARY is defined, so the imported
# target carries TETLIBRARY as a compile definition for every consumer.
#
# Result variables: TetGen_FOUND, TetGen_INCLUDE_DIR, TetGen_LIBRARY, TetGen_VERSION.
# Hints: TetGen_ROOT (CMake's <Package>_ROOT), or the cache entries above.

find_path(TetGen_INCLUDE_DIR NAMES tetgen.h PATH_SUFFIXES tetgen)
find_library(TetGen_LIBRARY NAMES tet tetgen)

if(TetGen_INCLUDE_DIR AND EXISTS "${TetGen_INCLUDE_DIR}/tetgen.h")
  # The header states the version in its banner: "// Version 1.5".
  file(STRINGS "${TetGen_INCLUDE_DIR}/tetgen.h" _tetgen_version_line
       REGEX "^// Version [0-9]+\\.[0-9]+" LIMIT_COUNT 1)
  if(_tetgen_version_line MATCHES "Version ([0-9]+\\.[0-9]+(\\.[0-9]+)?)")
    set(TetGen_VERSION "${CMAKE_MATCH_1}")
  endif()
  unset(_tetgen_version_line)
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(TetGen
  REQUIRED_VARS TetGen_LIBRARY TetGen_INCLUDE_DIR
  VERSION_VAR TetGen_VERSION)

if(TetGen_FOUND AND NOT TARGET TetGen::TetGen)
  add_library(TetGen::TetGen UNKNOWN IMPORTED)
  set_target_properties(TetGen::TetGen PROPERTIES
    IMPORTED_LOCATION "${TetGen_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${TetGen_INCLUDE_DIR}"
    INTERFACE_COMPILE_DEFINITIONS "TETLIBRARY")
endif()

mark_as_advanced(TetGen_INCLUDE_DIR TetGen_LIBRARY)
