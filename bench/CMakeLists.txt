find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)  # the anchor of the spatial benchmarks only
add_executable(hosmo_bench bench_main.cpp bench_model.cpp bench_sim.cpp bench_ident.cpp bench_observer.cpp bench_tune.cpp
               bench_spatial.cpp)
target_include_directories(hosmo_bench PRIVATE ${orocos_kdl_INCLUDE_DIRS}
                           ${PROJECT_SOURCE_DIR}/tests)  # panda_observer.hpp
target_link_libraries(hosmo_bench PRIVATE hosmo_tune hosmo_ident hosmo_io hosmo_sim hosmo_core benchmark::benchmark hosmo_warnings
                      ${orocos_kdl_LIBRARIES})
target_compile_definitions(hosmo_bench PRIVATE HOSMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
