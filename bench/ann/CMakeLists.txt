# The ANN trainer's kernels per ISA level (docs/benchmarks.md, "ANN trainer"). The side-by-side
# comparison with scikit-learn is the script compare_sklearn.sh beside this. Not installed.
add_executable(bench_ann bench_ann.cpp)
target_link_libraries(bench_ann PRIVATE harbour::ann benchmark::benchmark benchmark::benchmark_main)
harbour_set_warnings(bench_ann)
