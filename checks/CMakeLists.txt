# arbor::checks: mesh checks that need exact predicates (CGAL), used by more than one
# module (surface smoothing, outlet capping, the volume stage's input check).
find_package(CGAL REQUIRED)
add_library(arbor_checks self_intersection.cpp)
add_library(arbor::checks ALIAS arbor_checks)
target_include_directories(arbor_checks PUBLIC ${ARBOR_SOURCE_ROOT})
target_link_libraries(arbor_checks PUBLIC arbor::core PRIVATE CGAL::CGAL OpenMP::OpenMP_CXX)
target_compile_options(arbor_checks PRIVATE -Wall -Wextra)
