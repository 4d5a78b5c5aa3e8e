#pragma once
// The trainer's inner loops on raw arrays (internal to harbour::ann; not installed).
//
// Layout "batch-major": a batch of B samples of a layer with n units is one array of B·n doubles,
// unit j of sample s at [s + j·B] (column-major B × n). B is a multiple of kernel_rows, so every
// inner loop runs over whole chunks; rows past the real batch are padding whose deltas are zero.
// Weights W of a layer (out × in) are column-major: W(o, i) at [o + i·out].
//
// kernels.cpp builds kernels_impl.inc once per instruction-set level (baseline x86-64, v3 =
// AVX2, v4 = AVX-512; chosen at run time, see harbour/ann/isa.hpp) with floating-point
// contraction off and every sum in a fixed order, so each level rounds identically: a seed gives
// the same model on any x86-64 machine. No Eigen in there (its inline templates must not be
// built per level).

#include <cstddef>

namespace harbour::ann::kernels {

inline constexpr std::ptrdiff_t kernel_rows = 8;

// Hidden activation codes (same order as harbour::ann::activation).
enum class act : int { identity = 0, logistic = 1, tanh = 2, relu = 3 };

// z = act(x·Wᵀ + b): z (B × out), x (B × in), W (out × in), b (out).
void dense_forward(act a, double* z, const double* x, const double* w, const double* b,
    std::ptrdiff_t rows, int out, int in);

// below = (d·W) ⊙ act'(a_below): d (B × out) deltas of this layer, W (out × in), a_below the
// layer's input activations (B × in) for the derivative (nullptr: identity, i.e. no product).
void dense_backward(act a, double* below, const double* d, const double* w, const double* a_below,
    std::ptrdiff_t rows, int out, int in);

// Gradient of one layer, as sklearn: gw = (dᵀ·x + α·W)/n, gb = Σ_s d / n.
void dense_gradient(double* gw, double* gb, const double* d, const double* x, const double* w,
    double alpha, double n, std::ptrdiff_t rows, int out, int in);

// d = (y_hat − y) on the first `valid` rows, 0 on the padding rows; returns Σ (y_hat − y)².
double output_delta(double* d, const double* y_hat, const double* y, std::ptrdiff_t rows,
    std::ptrdiff_t valid, int out);

// Σ v² over n values.
double sum_squares(const double* v, std::ptrdiff_t n);

// Adam step on n parameters (sklearn's update): m, v moments; lr already bias-corrected.
void adam_step(double* theta, double* m, double* v, const double* g, std::ptrdiff_t n, double beta1,
    double beta2, double lr, double eps);

// In-place activation of n values.
void activate(act a, double* v, std::ptrdiff_t n);

} // namespace harbour::ann::kernels
