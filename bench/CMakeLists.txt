find_package(benchmark REQUIRED)
add_executable(solver_benchmark solver_benchmark.cpp)
target_link_libraries(solver_benchmark PRIVATE hjzones benchmark::benchmark)
add_executable(stream_benchmark stream_benchmark.cpp)
target_link_libraries(stream_benchmark PRIVATE hjzones benchmark::benchmark)
add_executable(zone_query_benchmark zone_query_benchmark.cpp)
target_link_libraries(zone_query_benchmark PRIVATE hjzones)
target_compile_definitions(zone_query_benchmark PRIVATE
  HJZONES_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
