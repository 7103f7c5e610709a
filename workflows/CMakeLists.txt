add_executable(arbormesh main.cpp)
target_link_libraries(arbormesh PRIVATE arbor::core)
