# A controller that embeds the hosmo runtime, built against an *installed*
# hosmo (cmake --install ... --prefix P; then -DCMAKE_PREFIX_PATH=P here).
cmake_minimum_required(VERSION 3.22)
project(hosmo_control_loop_example LANGUAGES CXX)
find_package(hosmo 0.1 REQUIRED)
add_executable(control_loop control_loop.cpp)
# hosmo::io only for load_observer() at start-up; the loop uses hosmo::core.
target_link_libraries(control_loop PRIVATE hosmo::io hosmo::core)
