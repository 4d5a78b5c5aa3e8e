# Cost of the SQLite log per sample (docs/benchmarks.md, "Logstore"). Not installed.
add_executable(bench_logstore bench_logstore.cpp)
target_link_libraries(bench_logstore PRIVATE harbour::logstore benchmark::benchmark
                                             benchmark::benchmark_main)
harbour_set_warnings(bench_logstore)
