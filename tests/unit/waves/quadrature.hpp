#pragma once
// Gauss–Legendre quadrature, written for the tests: the closed-form Froude–Krylov force is checked
// against a brute-force integral of the same pressure over the wetted box.

#include <cmath>
#include <numbers>
#include <vector>

namespace harbour::waves::test {

struct gauss_rule {
    std::vector<double> x, w; // nodes and weights on [−1, 1]
};

// Nodes by Newton's method on P_n from the Chebyshev-like first guess; exact to ~1e−15.
inline gauss_rule gauss_legendre(int n)
{
    gauss_rule r;
    r.x.resize(n);
    r.w.resize(n);
    for (int i = 0; i < n; ++i) {
        double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
        double dp = 0.0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1.0, p1 = x;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (x * p1 - p0) / (x * x - 1.0);
            const double dx = p1 / dp;
            x -= dx;
            if (std::abs(dx) < 1e-16) {
                break;
            }
        }
        r.x[i] = x;
        r.w[i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    return r;
}

// Composite rule on [a, b]: `panels` equal panels, each with the rule g.
template <class F> double integrate(F&& f, double a, double b, int panels, const gauss_rule& g)
{
    double sum = 0.0;
    const double h = (b - a) / panels;
    for (int p = 0; p < panels; ++p) {
        const double mid = a + (p + 0.5) * h;
        for (std::size_t i = 0; i < g.x.size(); ++i) {
            sum += g.w[i] * f(mid + 0.5 * h * g.x[i]);
        }
    }
    return 0.5 * h * sum;
}

} // namespace harbour::waves::test
