# The embeddable runtime alone: hosmo::core needs Eigen and nothing else.
# scripts/test.sh configures this against an install tree with Ceres, NLopt,
# yaml-cpp and OpenSSL made unfindable (CMAKE_DISABLE_FIND_PACKAGE_...).
cmake_minimum_required(VERSION 3.22)
project(hosmo_core_only_example LANGUAGES CXX)
find_package(hosmo 0.1 REQUIRED COMPONENTS core)
add_executable(core_only core_only.cpp)
target_link_libraries(core_only PRIVATE hosmo::core)
