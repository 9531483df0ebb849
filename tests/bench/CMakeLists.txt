# Google Benchmark programs (Release builds; not part of ctest's pass/fail). Run with scripts/bench.sh.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(flexlink_bench ${bench_sources})
target_link_libraries(flexlink_bench PRIVATE flexlink::flexlink flexlink_truth benchmark::benchmark benchmark::benchmark_main)
target_include_directories(flexlink_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(flexlink_bench PRIVATE FLEXLINK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
