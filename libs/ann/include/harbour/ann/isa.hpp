#pragma once
// Which build of the trainer's inner loops runs: "x86-64-v4" (AVX-512), "x86-64-v3" (AVX2) or
// "baseline". The best level the CPU has is chosen at start-up (or the one named by the
// environment variable HARBOUR_ANN_ISA, if runnable). Every level computes bit-identical
// results — the choice changes the speed only — which tests and benchmarks can check by
// switching it.

#include <string>
#include <string_view>
#include <vector>

namespace harbour::ann {

std::string_view kernel_isa();
std::vector<std::string> runnable_kernel_isas(); // best first; always ends with "baseline"
// Switches the level for the whole process (not while a training runs in another thread).
// Throws common::input_error if this CPU cannot run it.
void set_kernel_isa(std::string_view name);

} // namespace harbour::ann
