find_package(benchmark REQUIRED)
add_executable(hosmo_bench bench_main.cpp bench_model.cpp bench_sim.cpp bench_ident.cpp bench_observer.cpp bench_tune.cpp)
target_link_libraries(hosmo_bench PRIVATE hosmo_tune hosmo_ident hosmo_io hosmo_sim hosmo_core benchmark::benchmark hosmo_warnings)
target_compile_definitions(hosmo_bench PRIVATE HOSMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
