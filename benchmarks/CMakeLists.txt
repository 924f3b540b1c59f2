# Google Benchmark for the math (teleop::core), with the paper's parameters read from
# config/paper.yaml through teleop::config. Not a ctest test: run it by hand, e.g.
#   build/benchmarks/bench_core --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
# (see the comment at the top of bench_core.cpp for the callgrind instruction-count mode).
find_package(benchmark REQUIRED)

add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE teleop::core teleop::config benchmark::benchmark
  teleop_warnings)
target_compile_definitions(bench_core PRIVATE TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
