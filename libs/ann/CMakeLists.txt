# harbour::ann — the MLP, its trainer (sklearn-compatible Adam), the model file, the grid search.
# Pure C++ on Eigen; no DDS, no database.
harbour_add_library(ann
  SOURCES src/random.cpp src/mlp.cpp src/train.cpp src/kernels.cpp src/model.cpp src/fit.cpp src/features.cpp
  DEPS harbour::common Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
# The inner loops: no contraction of a·b + c into FMA, so that every ISA level of kernels.cpp
# (baseline, AVX2, AVX-512; see kernels.hpp) rounds identically and a seed gives one model on
# any x86-64 machine; no errno from sqrt (v ≥ 0 there) and no FP traps (we never read the FP
# exception flags), which change no result but let the Adam and activation loops vectorise; -O3
# whatever the build type asks for: this file is the trainer's hot path.
set_source_files_properties(src/kernels.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-fno-trapping-math;-O3")
