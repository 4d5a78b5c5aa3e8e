// Inner loops of the trainer, built three times — baseline x86-64 (SSE2), x86-64-v3 (AVX2) and
// x86-64-v4 (AVX-512) — from the one algorithm in kernels_impl.inc, and dispatched at run time to
// the best level the CPU has. Floating-point contraction is off for this file (CMakeLists.txt)
// and the algorithm fixes the order of every sum, so all three levels give bit-identical
// results: one seed, one model, on any x86-64 machine. No Eigen in here, because its inline
// templates would be instantiated once per level and the linker would keep an arbitrary one.

#include "kernels.hpp"

#include "harbour/ann/isa.hpp"
#include "harbour/common/error.hpp"

#include <atomic>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <string>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define HARBOUR_ANN_X86_LEVELS 1
#else
#define HARBOUR_ANN_X86_LEVELS 0
#endif

namespace harbour::ann::kernels {

namespace {

struct table {
    const char* name;
    void (*dense_forward)(
        act, double*, const double*, const double*, const double*, std::ptrdiff_t, int, int);
    void (*dense_backward)(
        act, double*, const double*, const double*, const double*, std::ptrdiff_t, int, int);
    void (*dense_gradient)(double*, double*, const double*, const double*, const double*, double,
        double, std::ptrdiff_t, int, int);
    double (*output_delta)(
        double*, const double*, const double*, std::ptrdiff_t, std::ptrdiff_t, int);
    double (*sum_squares)(const double*, std::ptrdiff_t);
    void (*adam_step)(
        double*, double*, double*, const double*, std::ptrdiff_t, double, double, double, double);
    void (*activate)(act, double*, std::ptrdiff_t);
};

#define HARBOUR_ANN_TABLE(ns, label)                                                               \
    table                                                                                          \
    {                                                                                              \
        label, &ns::dense_forward, &ns::dense_backward, &ns::dense_gradient, &ns::output_delta,    \
            &ns::sum_squares, &ns::adam_step, &ns::activate                                        \
    }

// Baseline. On x86-64 the chunk is four SSE2 registers; elsewhere an array of eight doubles with
// element-wise operators that the compiler maps onto whatever vector registers it has.
namespace baseline {
#if HARBOUR_ANN_X86_LEVELS
typedef double v2d __attribute__((vector_size(16), aligned(8)));
struct chunk {
    v2d q[4];
};
[[gnu::always_inline]] inline chunk load(const double* p)
{
    const auto* v = reinterpret_cast<const v2d*>(p);
    return {{v[0], v[1], v[2], v[3]}};
}
[[gnu::always_inline]] inline void store(double* p, const chunk& c)
{
    auto* v = reinterpret_cast<v2d*>(p);
    for (int q = 0; q < 4; ++q) {
        v[q] = c.q[q];
    }
}
[[gnu::always_inline]] inline chunk splat(double x)
{
    const v2d v = {x, x};
    return {{v, v, v, v}};
}
[[gnu::always_inline]] inline double lane(const chunk& c, int l)
{
    return c.q[l / 2][l % 2];
}
[[gnu::always_inline]] inline chunk operator+(const chunk& a, const chunk& b)
{
    return {{a.q[0] + b.q[0], a.q[1] + b.q[1], a.q[2] + b.q[2], a.q[3] + b.q[3]}};
}
[[gnu::always_inline]] inline chunk operator*(const chunk& a, const chunk& b)
{
    return {{a.q[0] * b.q[0], a.q[1] * b.q[1], a.q[2] * b.q[2], a.q[3] * b.q[3]}};
}
#else
struct chunk {
    double v[8];
};
[[gnu::always_inline]] inline chunk load(const double* p)
{
    chunk c;
    for (int l = 0; l < 8; ++l) {
        c.v[l] = p[l];
    }
    return c;
}
[[gnu::always_inline]] inline void store(double* p, const chunk& c)
{
    for (int l = 0; l < 8; ++l) {
        p[l] = c.v[l];
    }
}
[[gnu::always_inline]] inline chunk splat(double x)
{
    chunk c;
    for (int l = 0; l < 8; ++l) {
        c.v[l] = x;
    }
    return c;
}
[[gnu::always_inline]] inline double lane(const chunk& c, int l)
{
    return c.v[l];
}
[[gnu::always_inline]] inline chunk operator+(const chunk& a, const chunk& b)
{
    chunk c;
    for (int l = 0; l < 8; ++l) {
        c.v[l] = a.v[l] + b.v[l];
    }
    return c;
}
[[gnu::always_inline]] inline chunk operator*(const chunk& a, const chunk& b)
{
    chunk c;
    for (int l = 0; l < 8; ++l) {
        c.v[l] = a.v[l] * b.v[l];
    }
    return c;
}
#endif
constexpr int kAxpyBlock = 2;
constexpr int kAxpyChunks = 1;
constexpr int kDotOut = 1;
constexpr int kDotIn = 2;
#include "kernels_impl.inc"
} // namespace baseline

#if HARBOUR_ANN_X86_LEVELS

#pragma GCC push_options
#pragma GCC target("arch=x86-64-v3")
namespace v3 {
// Two 256-bit registers.
typedef double v4d __attribute__((vector_size(32), aligned(8)));
struct chunk {
    v4d lo, hi;
};
[[gnu::always_inline]] inline chunk load(const double* p)
{
    return {*reinterpret_cast<const v4d*>(p), *reinterpret_cast<const v4d*>(p + 4)};
}
[[gnu::always_inline]] inline void store(double* p, const chunk& c)
{
    *reinterpret_cast<v4d*>(p) = c.lo;
    *reinterpret_cast<v4d*>(p + 4) = c.hi;
}
[[gnu::always_inline]] inline chunk splat(double x)
{
    const v4d v = {x, x, x, x};
    return {v, v};
}
[[gnu::always_inline]] inline double lane(const chunk& c, int l)
{
    return l < 4 ? c.lo[l] : c.hi[l - 4];
}
[[gnu::always_inline]] inline chunk operator+(const chunk& a, const chunk& b)
{
    return {a.lo + b.lo, a.hi + b.hi};
}
[[gnu::always_inline]] inline chunk operator*(const chunk& a, const chunk& b)
{
    return {a.lo * b.lo, a.hi * b.hi};
}
constexpr int kAxpyBlock = 4;
constexpr int kAxpyChunks = 1;
constexpr int kDotOut = 1;
constexpr int kDotIn = 4;
#include "kernels_impl.inc"
} // namespace v3
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("arch=x86-64-v4")
namespace v4 {
// One 512-bit register.
typedef double chunk __attribute__((vector_size(64), aligned(8)));
[[gnu::always_inline]] inline chunk load(const double* p)
{
    return *reinterpret_cast<const chunk*>(p);
}
[[gnu::always_inline]] inline void store(double* p, chunk c)
{
    *reinterpret_cast<chunk*>(p) = c;
}
[[gnu::always_inline]] inline chunk splat(double x)
{
    return chunk{} + x;
}
[[gnu::always_inline]] inline double lane(chunk c, int l)
{
    return c[l];
}
// Blocking measured on a Zen 5 (bench/ann: 5×15 batch 35 → 26 µs): 16 accumulators in the axpy,
// 25 in the gradient, of the 32 registers.
constexpr int kAxpyBlock = 8;
constexpr int kAxpyChunks = 2;
constexpr int kDotOut = 5;
constexpr int kDotIn = 5;
#include "kernels_impl.inc"
} // namespace v4
#pragma GCC pop_options

#endif

const table baseline_table = HARBOUR_ANN_TABLE(baseline, "baseline");
#if HARBOUR_ANN_X86_LEVELS
const table v3_table = HARBOUR_ANN_TABLE(v3, "x86-64-v3");
const table v4_table = HARBOUR_ANN_TABLE(v4, "x86-64-v4");
#endif

// Levels this CPU can run, best first.
std::vector<const table*> runnable()
{
    std::vector<const table*> out;
#if HARBOUR_ANN_X86_LEVELS
    __builtin_cpu_init();
    if (__builtin_cpu_supports("x86-64-v4")) {
        out.push_back(&v4_table);
    }
    if (__builtin_cpu_supports("x86-64-v3")) {
        out.push_back(&v3_table);
    }
#endif
    out.push_back(&baseline_table);
    return out;
}

const table* find(std::string_view name)
{
    for (const table* t : runnable()) {
        if (name == t->name) {
            return t;
        }
    }
    return nullptr;
}

const table* initial()
{
    // HARBOUR_ANN_ISA lets a benchmark or test pin a lower level; unknown or unavailable names
    // fall back to the best level (the results are the same anyway, only the speed differs).
    if (const char* env = std::getenv("HARBOUR_ANN_ISA")) {
        if (const table* t = find(env)) {
            return t;
        }
    }
    return runnable().front();
}

std::atomic<const table*>& active()
{
    static std::atomic<const table*> t{initial()};
    return t;
}

const table& k()
{
    return *active().load(std::memory_order_relaxed);
}

} // namespace

void dense_forward(act a, double* z, const double* x, const double* w, const double* b,
    std::ptrdiff_t rows, int out, int in)
{
    k().dense_forward(a, z, x, w, b, rows, out, in);
}

void dense_backward(act a, double* below, const double* d, const double* w, const double* a_below,
    std::ptrdiff_t rows, int out, int in)
{
    k().dense_backward(a, below, d, w, a_below, rows, out, in);
}

void dense_gradient(double* gw, double* gb, const double* d, const double* x, const double* w,
    double alpha, double n, std::ptrdiff_t rows, int out, int in)
{
    k().dense_gradient(gw, gb, d, x, w, alpha, n, rows, out, in);
}

double output_delta(double* d, const double* y_hat, const double* y, std::ptrdiff_t rows,
    std::ptrdiff_t valid, int out)
{
    return k().output_delta(d, y_hat, y, rows, valid, out);
}

double sum_squares(const double* v, std::ptrdiff_t n)
{
    return k().sum_squares(v, n);
}

void adam_step(double* theta, double* m, double* v, const double* g, std::ptrdiff_t n, double beta1,
    double beta2, double lr, double eps)
{
    k().adam_step(theta, m, v, g, n, beta1, beta2, lr, eps);
}

void activate(act a, double* v, std::ptrdiff_t n)
{
    k().activate(a, v, n);
}

} // namespace harbour::ann::kernels

namespace harbour::ann {

std::string_view kernel_isa()
{
    return kernels::k().name;
}

std::vector<std::string> runnable_kernel_isas()
{
    std::vector<std::string> out;
    for (const auto* t : kernels::runnable()) {
        out.emplace_back(t->name);
    }
    return out;
}

void set_kernel_isa(std::string_view name)
{
    const auto* t = kernels::find(name);
    if (t == nullptr) {
        std::string list;
        for (const auto& n : runnable_kernel_isas()) {
            list += (list.empty() ? "" : ", ") + n;
        }
        throw common::input_error("kernel level '" + std::string(name)
            + "' is not available on this CPU (available: " + list + ")");
    }
    kernels::active().store(t, std::memory_order_relaxed);
}

} // namespace harbour::ann
