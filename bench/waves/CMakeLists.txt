# Wave model cost per evaluation (docs/benchmarks.md, "Waves"); the campaign ratio is the script
# campaign_ratio.sh beside it. Not installed.
add_executable(bench_waves bench_waves.cpp)
target_link_libraries(bench_waves PRIVATE harbour::waves benchmark::benchmark
                                          benchmark::benchmark_main)
harbour_set_warnings(bench_waves)
