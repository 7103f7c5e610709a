# Benchmark programs: they print figures (time per stage, triangles per second, peak
# memory); they are not tests. Run them with scripts/bench.sh.
add_executable(image_bench image_bench.cpp)
target_link_libraries(image_bench PRIVATE arbor::workflows arbor::segmentation arbor::surface)
