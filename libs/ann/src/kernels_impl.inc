// The kernel algorithms, included once per instruction-set level by kernels.cpp inside a
// namespace that defines:
//   chunk                 eight doubles (rows s0..s0+7 of one unit) in that level's registers
//   load(p), store(p, c), splat(x), lane(c, l), and chunk + chunk, chunk * chunk
//   kAxpyBlock            outputs per axpy block (register blocking; does not change results)
//   kAxpyChunks           chunks (8 rows each) per axpy block (ditto)
//   kDotOut, kDotIn       outputs × inputs per gradient block (ditto)
// Results depend only on the order of operations written here, which is the same for every
// level: an axpy sums over its inputs in index order; a dot product keeps one partial sum per
// row modulo 8 (the chunk lanes) and adds them in lane order. (Contraction into FMA is off.)

#define HARBOUR_ANN_INLINE [[gnu::always_inline]] inline

HARBOUR_ANN_INLINE double exp_kernel(double x)
{
    // e^x to about 1 ulp for |x| ≤ 708 (clamped outside; NaN stays NaN): x = n·ln2 + r with
    // |r| ≤ ln2/2, e^r by its Taylor series to degree 13 (truncation < 1e−17), 2ⁿ built in the
    // exponent bits. Branch-free so that it vectorises; n is read from the low bits of
    // x·log2(e) + 1.5·2⁵², which rounds to nearest.
    x = x < -708.0 ? -708.0 : x;
    x = x > 708.0 ? 708.0 : x;
    constexpr double shifter = 0x1.8p52;
    constexpr double log2e = 0x1.71547652b82fep0;
    constexpr double ln2_hi = 0x1.62e42fee00000p-1; // trailing zeros: n·ln2_hi is exact
    constexpr double ln2_lo = 0x1.a39ef35793c76p-33;
    const double t = x * log2e + shifter;
    const double n = t - shifter;
    double r = x - n * ln2_hi;
    r = r - n * ln2_lo;
    double p = 1.0 / 6227020800.0; // 1/13!
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    const std::int64_t k = std::bit_cast<std::int64_t>(t) - std::bit_cast<std::int64_t>(shifter);
    return p * std::bit_cast<double>((k + 1023) << 52);
}

template <act A> HARBOUR_ANN_INLINE void activate_n(double* __restrict v, std::ptrdiff_t n)
{
    for (std::ptrdiff_t k = 0; k < n; ++k) {
        if constexpr (A == act::relu) {
            v[k] = v[k] > 0.0 ? v[k] : 0.0;
        } else if constexpr (A == act::logistic) {
            v[k] = 1.0 / (1.0 + exp_kernel(-v[k]));
        } else if constexpr (A == act::tanh) {
            // tanh(z) = 2/(1 + e^{−2z}) − 1: absolute error ~1e−16 near 0, exact limits ±1.
            v[k] = 2.0 / (1.0 + exp_kernel(-2.0 * v[k])) - 1.0;
        }
    }
}

HARBOUR_ANN_INLINE void activate_any(act a, double* v, std::ptrdiff_t n)
{
    switch (a) {
    case act::identity:
        break;
    case act::logistic:
        activate_n<act::logistic>(v, n);
        break;
    case act::tanh:
        activate_n<act::tanh>(v, n);
        break;
    case act::relu:
        activate_n<act::relu>(v, n);
        break;
    }
}

// z(s, j) = init(j) + Σ_i x(s, i)·m(j, i) for JB consecutive j from j0, m(j, i) = m[j·mj + i·mi],
// rows [0, rows) in groups of C chunks (C·8 rows share each broadcast weight), then single chunks.
template <int JB, int C>
HARBOUR_ANN_INLINE void axpy_rows(double* __restrict z, const double* __restrict x,
                                  const double* __restrict m, const double* __restrict init,
                                  std::ptrdiff_t rows, std::ptrdiff_t s_begin, std::ptrdiff_t s_end,
                                  int nsum, std::ptrdiff_t mj, std::ptrdiff_t mi, int j0)
{
    for (std::ptrdiff_t s0 = s_begin; s0 + 8 * C <= s_end; s0 += 8 * C) {
        chunk acc[JB][C];
        for (int jj = 0; jj < JB; ++jj) {
            const chunk b = splat(init != nullptr ? init[j0 + jj] : 0.0);
            for (int c = 0; c < C; ++c) {
                acc[jj][c] = b;
            }
        }
        for (int i = 0; i < nsum; ++i) {
            chunk xi[C];
            for (int c = 0; c < C; ++c) {
                xi[c] = load(x + i * rows + s0 + 8 * c);
            }
            for (int jj = 0; jj < JB; ++jj) {
                const chunk w = splat(m[(j0 + jj) * mj + i * mi]);
                for (int c = 0; c < C; ++c) {
                    acc[jj][c] = acc[jj][c] + xi[c] * w;
                }
            }
        }
        for (int jj = 0; jj < JB; ++jj) {
            for (int c = 0; c < C; ++c) {
                store(z + (j0 + jj) * rows + s0 + 8 * c, acc[jj][c]);
            }
        }
    }
}

template <int JB>
HARBOUR_ANN_INLINE void axpy_block(double* __restrict z, const double* __restrict x,
                                   const double* __restrict m, const double* __restrict init,
                                   std::ptrdiff_t rows, int nsum, std::ptrdiff_t mj,
                                   std::ptrdiff_t mi, int j0)
{
    constexpr std::ptrdiff_t group = 8 * kAxpyChunks;
    const std::ptrdiff_t grouped = rows / group * group;
    axpy_rows<JB, kAxpyChunks>(z, x, m, init, rows, 0, grouped, nsum, mj, mi, j0);
    axpy_rows<JB, 1>(z, x, m, init, rows, grouped, rows, nsum, mj, mi, j0);
}

// The remainder block (fewer than JB outputs), by compile-time recursion down to 1.
template <int JB>
HARBOUR_ANN_INLINE void axpy_rest(int rest, double* z, const double* x, const double* m,
    const double* init, std::ptrdiff_t rows, int nsum, std::ptrdiff_t mj, std::ptrdiff_t mi, int j0)
{
    if constexpr (JB > 0) {
        if (rest == JB) {
            axpy_block<JB>(z, x, m, init, rows, nsum, mj, mi, j0);
        } else {
            axpy_rest<JB - 1>(rest, z, x, m, init, rows, nsum, mj, mi, j0);
        }
    }
}

HARBOUR_ANN_INLINE void axpy(double* z, const double* x, const double* m, const double* init,
    std::ptrdiff_t rows, int nout, int nsum, std::ptrdiff_t mj, std::ptrdiff_t mi)
{
    int j = 0;
    for (; j + kAxpyBlock <= nout; j += kAxpyBlock) {
        axpy_block<kAxpyBlock>(z, x, m, init, rows, nsum, mj, mi, j);
    }
    axpy_rest<kAxpyBlock - 1>(nout - j, z, x, m, init, rows, nsum, mj, mi, j);
}

// g(o, i) = Σ_s d(s, o)·x(s, i) for OB × IB entries starting at (o0, i0).
template <int OB, int IB>
HARBOUR_ANN_INLINE void dot_block(double* __restrict g, const double* __restrict d,
    const double* __restrict x, std::ptrdiff_t rows, int out, int o0, int i0)
{
    chunk acc[OB][IB];
    for (int oo = 0; oo < OB; ++oo) {
        for (int ii = 0; ii < IB; ++ii) {
            acc[oo][ii] = splat(0.0);
        }
    }
    for (std::ptrdiff_t s = 0; s < rows; s += 8) {
        chunk xs[IB];
        for (int ii = 0; ii < IB; ++ii) {
            xs[ii] = load(x + (i0 + ii) * rows + s);
        }
        for (int oo = 0; oo < OB; ++oo) {
            const chunk ds = load(d + (o0 + oo) * rows + s);
            for (int ii = 0; ii < IB; ++ii) {
                acc[oo][ii] = acc[oo][ii] + ds * xs[ii];
            }
        }
    }
    for (int oo = 0; oo < OB; ++oo) {
        for (int ii = 0; ii < IB; ++ii) {
            double t = lane(acc[oo][ii], 0);
            for (int l = 1; l < 8; ++l) {
                t += lane(acc[oo][ii], l);
            }
            g[(o0 + oo) + (i0 + ii) * out] = t;
        }
    }
}

template <int OB, int IB>
HARBOUR_ANN_INLINE void dot_in_rest(int rest, double* g, const double* d, const double* x,
    std::ptrdiff_t rows, int out, int o0, int i0)
{
    if constexpr (IB > 0) {
        if (rest == IB) {
            dot_block<OB, IB>(g, d, x, rows, out, o0, i0);
        } else {
            dot_in_rest<OB, IB - 1>(rest, g, d, x, rows, out, o0, i0);
        }
    }
}

template <int OB>
HARBOUR_ANN_INLINE void dot_row(
    double* g, const double* d, const double* x, std::ptrdiff_t rows, int out, int in, int o0)
{
    int i = 0;
    for (; i + kDotIn <= in; i += kDotIn) {
        dot_block<OB, kDotIn>(g, d, x, rows, out, o0, i);
    }
    dot_in_rest<OB, kDotIn - 1>(in - i, g, d, x, rows, out, o0, i);
}

template <int OB>
HARBOUR_ANN_INLINE void dot_out_rest(int rest, double* g, const double* d, const double* x,
    std::ptrdiff_t rows, int out, int in, int o0)
{
    if constexpr (OB > 0) {
        if (rest == OB) {
            dot_row<OB>(g, d, x, rows, out, in, o0);
        } else {
            dot_out_rest<OB - 1>(rest, g, d, x, rows, out, in, o0);
        }
    }
}

// Σ over n values in 4 interleaved partial sums, added in order.
HARBOUR_ANN_INLINE double sum4(const double* v, std::ptrdiff_t n, bool squares)
{
    double acc[4] = {};
    std::ptrdiff_t k = 0;
    for (; k + 4 <= n; k += 4) {
        for (int l = 0; l < 4; ++l) {
            acc[l] += squares ? v[k + l] * v[k + l] : v[k + l];
        }
    }
    for (int l = 0; k < n; ++k, ++l) {
        acc[l] += squares ? v[k] * v[k] : v[k];
    }
    return ((acc[0] + acc[1]) + acc[2]) + acc[3];
}

void dense_forward(act a, double* z, const double* x, const double* w, const double* b,
    std::ptrdiff_t rows, int out, int in)
{
    axpy(z, x, w, b, rows, out, in, 1, out);
    activate_any(a, z, rows * out);
}

void dense_backward(act a, double* __restrict below, const double* d, const double* w,
    const double* __restrict a_below, std::ptrdiff_t rows, int out, int in)
{
    axpy(below, d, w, nullptr, rows, in, out, out, 1);
    const std::ptrdiff_t n = rows * in;
    switch (a) {
    case act::identity:
        break;
    case act::logistic:
        for (std::ptrdiff_t k = 0; k < n; ++k) {
            below[k] = below[k] * (a_below[k] * (1.0 - a_below[k]));
        }
        break;
    case act::tanh:
        for (std::ptrdiff_t k = 0; k < n; ++k) {
            below[k] = below[k] * (1.0 - a_below[k] * a_below[k]);
        }
        break;
    case act::relu:
        for (std::ptrdiff_t k = 0; k < n; ++k) {
            below[k] = a_below[k] > 0.0 ? below[k] : 0.0;
        }
        break;
    }
}

void dense_gradient(double* __restrict gw, double* __restrict gb, const double* d, const double* x,
    const double* __restrict w, double alpha, double n, std::ptrdiff_t rows, int out, int in)
{
    int o = 0;
    for (; o + kDotOut <= out; o += kDotOut) {
        dot_row<kDotOut>(gw, d, x, rows, out, in, o);
    }
    dot_out_rest<kDotOut - 1>(out - o, gw, d, x, rows, out, in, o);
    const std::ptrdiff_t nw = static_cast<std::ptrdiff_t>(out) * in;
    for (std::ptrdiff_t k = 0; k < nw; ++k) {
        gw[k] = (gw[k] + alpha * w[k]) / n;
    }
    for (int j = 0; j < out; ++j) {
        gb[j] = sum4(d + j * rows, rows, false) / n;
    }
}

double output_delta(double* __restrict d, const double* __restrict y_hat,
    const double* __restrict y, std::ptrdiff_t rows, std::ptrdiff_t valid, int out)
{
    double acc[4] = {};
    for (int j = 0; j < out; ++j) {
        const double* yh = y_hat + j * rows;
        const double* yt = y + j * rows;
        double* dj = d + j * rows;
        for (std::ptrdiff_t s = 0; s < rows; s += 4) {
            for (int l = 0; l < 4; ++l) {
                const double e = s + l < valid ? yh[s + l] - yt[s + l] : 0.0;
                dj[s + l] = e;
                acc[l] += e * e;
            }
        }
    }
    return ((acc[0] + acc[1]) + acc[2]) + acc[3];
}

double sum_squares(const double* v, std::ptrdiff_t n)
{
    return sum4(v, n, true);
}

void adam_step(double* __restrict theta, double* __restrict m, double* __restrict v,
    const double* __restrict g, std::ptrdiff_t n, double beta1, double beta2, double lr, double eps)
{
    const double c1 = 1.0 - beta1;
    const double c2 = 1.0 - beta2;
    for (std::ptrdiff_t k = 0; k < n; ++k) {
        m[k] = beta1 * m[k] + c1 * g[k];
        v[k] = beta2 * v[k] + c2 * (g[k] * g[k]);
        theta[k] = theta[k] + -lr * m[k] / (__builtin_sqrt(v[k]) + eps);
    }
}

void activate(act a, double* v, std::ptrdiff_t n)
{
    activate_any(a, v, n);
}

#undef HARBOUR_ANN_INLINE
