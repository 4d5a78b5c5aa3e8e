# Google Benchmark programs of the plant model (docs/benchmarks.md, "Dynamics"). Not installed.
add_executable(bench_dynamics bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE harbour::dynamics harbour::config benchmark::benchmark
                                             benchmark::benchmark_main)
target_compile_definitions(bench_dynamics PRIVATE HARBOUR_BIN="$<TARGET_FILE:harbour>")
harbour_set_warnings(bench_dynamics)
add_dependencies(bench_dynamics harbour)
