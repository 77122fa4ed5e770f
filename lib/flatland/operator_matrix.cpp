#include "flatland/operator_matrix.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <string>

#include "basis/two_scale.h"
#include "kernel/kernel.h"
#include "kernel/quadrature.h"
#include "util/check.h"
#include "util/error.h"

namespace wavelux::flatland {

// ---- names and geometry ---------------------------------------------------------------------

Configuration ParseConfiguration(std::string_view name) {
    if (name == "parallel") return Configuration::kParallel;
    if (name == "perpendicular") return Configuration::kPerpendicular;
    throw SettingsError(fmt::format(
        "unknown flatland configuration '{}' (available: parallel, perpendicular)", name));
}

Realization ParseRealization(std::string_view name) {
    if (name == "nodal") return Realization::kNodal;
    if (name == "standard") return Realization::kStandard;
    if (name == "nonstandard") return Realization::kNonStandard;
    throw SettingsError(
        fmt::format("unknown realization '{}' (available: nodal, standard, nonstandard)", name));
}

const char* Name(Configuration c) {
    return c == Configuration::kParallel ? "parallel" : "perpendicular";
}

const char* Name(Realization r) {
    switch (r) {
        case Realization::kNodal:
            return "nodal";
        case Realization::kStandard:
            return "standard";
        case Realization::kNonStandard:
            return "nonstandard";
    }
    return "?";
}

Geometry GeometryOf(Configuration c) {
    Geometry g;
    g.receiver = {{0, 0}, {1, 0}, {0, 1}};
    if (c == Configuration::kParallel)
        g.source = {{0, 1}, {1, 1}, {0, -1}};
    else
        g.source = {{0, 0}, {0, 1}, {1, 0}};
    return g;
}

namespace {

double Distance(Vec2 p, Vec2 q) {
    return std::hypot(p.x - q.x, p.y - q.y);
}

double PointSegmentDistance(Vec2 p, Vec2 a, Vec2 b) {
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double l2 = dx * dx + dy * dy;
    const double t = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0;
    return Distance(p, {a.x + t * dx, a.y + t * dy});
}

// Distance between two segments that do not cross.
double SegmentDistance(Vec2 a0, Vec2 a1, Vec2 b0, Vec2 b1) {
    return std::min({PointSegmentDistance(a0, b0, b1), PointSegmentDistance(a1, b0, b1),
                     PointSegmentDistance(b0, a0, a1), PointSegmentDistance(b1, a0, a1)});
}

bool IsBoxFamily(std::string_view family) {
    return family == "haar" || family == "f2";
}

}  // namespace

double CrossedStrings(Vec2 a0, Vec2 a1, Vec2 b0, Vec2 b1) {
    // (|a0b1| − |a0b0|) + (|a1b0| − |a1b1|), each difference |u−v| − |u−w| written as
    // (w − v)·(2u − v − w) / (|u−v| + |u−w|): for small pieces far apart the value is ~h² while
    // the distances are ~1, and the direct sum would lose ~log10(1/h²) digits.
    auto difference = [](Vec2 u, Vec2 v, Vec2 w) {
        const double num =
            (w.x - v.x) * (2 * u.x - v.x - w.x) + (w.y - v.y) * (2 * u.y - v.y - w.y);
        const double den = Distance(u, v) + Distance(u, w);
        return den > 0 ? num / den : 0.0;
    };
    return 0.5 * std::abs(difference(a0, b1, b0) + difference(a1, b0, b1));
}

void CheckElementCount(int n, std::string_view what) {
    if (n < 2 || !std::has_single_bit(static_cast<unsigned>(n)))
        throw SettingsError(fmt::format("{} must be a power of two >= 2 (got {})", what, n));
}

int NodalSize(std::string_view family, int n) {
    return n * FiltersFor(family).m;
}

// ---- nodal matrix ---------------------------------------------------------------------------

namespace {

constexpr int kMaxM = 4;

// Piece pairs closer than this many times their size are subdivided (quadtree).
constexpr double kAdmissible = 2;

// Gauss–Legendre order for a piece pair whose distance is `ratio` times its size (ratio >= 2).
// For an analytic integrand the error of a p-point rule decays like ρ^(−2p), ρ the
// Bernstein-ellipse parameter of the nearest kernel singularity (r = 0 continued into the
// complex plane), about 2 + 4·ratio; aim for ~1e-13 relative. The polynomial factors (degree
// M − 1 on each side) use up M − 1 of the points.
int GaussOrderFor(double ratio, int m) {
    const double rho = 2 + 4 * ratio;
    const int p = static_cast<int>(std::ceil(6.5 / std::log10(rho))) + m - 1;
    return std::clamp(p, 2, kMaxGaussOrder);
}

// Accumulates h ∫∫ φ_a(u) φ_b(v) K(A((i+u)h), B((j+v)h)) du dv over pieces of [0,1]².
struct BlockIntegrator {
    const Geometry& g;
    int m;
    double h;
    int i, j;
    double* acc;  // m×m

    Vec2 A(double u) const { return g.receiver.At((i + u) * h); }
    Vec2 B(double v) const { return g.source.At((j + v) * h); }

    void Point(double u, double v, double w) const {
        const double k = w * PointKernel2D(A(u), g.receiver.normal, B(v), g.source.normal);
        if (k == 0) return;
        double pa[kMaxM], pb[kMaxM];
        for (int a = 0; a < m; ++a) pa[a] = Legendre01(a, u);
        for (int b = 0; b < m; ++b) pb[b] = Legendre01(b, v);
        for (int a = 0; a < m; ++a)
            for (int b = 0; b < m; ++b) acc[a * m + b] += k * pa[a] * pb[b];
    }

    void Gauss(double u0, double u1, double v0, double v1, int p) const {
        const GaussRule& r = GaussLegendre(p);
        double pa[kMaxGaussOrder][kMaxM], pb[kMaxGaussOrder][kMaxM];
        Vec2 xa[kMaxGaussOrder], xb[kMaxGaussOrder];
        for (int q = 0; q < p; ++q) {
            const double u = u0 + (u1 - u0) * r.x[q], v = v0 + (v1 - v0) * r.x[q];
            xa[q] = A(u);
            xb[q] = B(v);
            for (int a = 0; a < m; ++a) {
                pa[q][a] = Legendre01(a, u);
                pb[q][a] = Legendre01(a, v);
            }
        }
        const double area = (u1 - u0) * (v1 - v0);
        for (int q = 0; q < p; ++q)
            for (int l = 0; l < p; ++l) {
                const double k = area * r.w[q] * r.w[l] *
                                 PointKernel2D(xa[q], g.receiver.normal, xb[l], g.source.normal);
                for (int a = 0; a < m; ++a) {
                    const double ka = k * pa[q][a];
                    for (int b = 0; b < m; ++b) acc[a * m + b] += ka * pb[l][b];
                }
            }
    }

    // The pieces touch at A(uc) = B(vc); du, dv are the signed piece lengths (in u, v) pointing
    // away from the corner. Duffy: split into the triangles β <= α and α < β of the local
    // square (α, β) ∈ [0,1]², map each with (ρ, σ) → (ρ, ρσ) or (ρσ, ρ), Jacobian ρ. Near
    // a corner of two straight segments K is homogeneous of degree −1, so ρ·K depends on σ
    // only (smooth, poles at σ = ±i) and the ρ-direction is polynomial: Gauss is exact there.
    void Duffy(double uc, double du, double vc, double dv) const {
        const GaussRule& r = GaussLegendre(kMaxGaussOrder);
        const double jac = std::abs(du * dv);
        for (int tri = 0; tri < 2; ++tri)
            for (int q = 0; q < r.n; ++q)
                for (int half = 0; half < 2; ++half)
                    for (int l = 0; l < r.n; ++l) {
                        const double rho = r.x[q];
                        const double sigma = 0.5 * (half + r.x[l]);
                        const double alpha = tri == 0 ? rho : rho * sigma;
                        const double beta = tri == 0 ? rho * sigma : rho;
                        Point(uc + du * alpha, vc + dv * beta, jac * rho * r.w[q] * 0.5 * r.w[l]);
                    }
    }

    void Cell(double u0, double u1, double v0, double v1, int depth) const {
        const Vec2 a0 = A(u0), a1 = A(u1), b0 = B(v0), b1 = B(v1);
        const double size = h * std::max(u1 - u0, v1 - v0);
        const double d = SegmentDistance(a0, a1, b0, b1);
        if (d <= 1e-12 * size) {
            const double us[2] = {u0, u1}, vs[2] = {v0, v1};
            for (int cu = 0; cu < 2; ++cu)
                for (int cv = 0; cv < 2; ++cv)
                    if (Distance(A(us[cu]), B(vs[cv])) <= 1e-12 * size) {
                        Duffy(us[cu], us[1 - cu] - us[cu], vs[cv], vs[1 - cv] - vs[cv]);
                        return;
                    }
            throw InternalError("flatland segments touch away from their endpoints");
        }
        if (d < kAdmissible * size) {
            WAVELUX_CHECK(depth < 60);
            const double um = 0.5 * (u0 + u1), vm = 0.5 * (v0 + v1);
            Cell(u0, um, v0, vm, depth + 1);
            Cell(um, u1, v0, vm, depth + 1);
            Cell(u0, um, vm, v1, depth + 1);
            Cell(um, u1, vm, v1, depth + 1);
            return;
        }
        Gauss(u0, u1, v0, v1, GaussOrderFor(d / size, m));
    }
};

}  // namespace

void LegendreBlock(const Geometry& g, int m, int n, int i, int j, double* block) {
    WAVELUX_CHECK(m >= 1 && m <= kMaxM);
    std::fill(block, block + m * m, 0.0);
    const BlockIntegrator integrator{g, m, 1.0 / n, i, j, block};
    integrator.Cell(0, 1, 0, 1, 0);
    // Orthonormal functions φ/√h on both sides, ds dt = h² du dv: a factor h overall.
    for (int k = 0; k < m * m; ++k) block[k] /= n;
}

template <typename T>
void FillNodal(Configuration c, std::string_view family, int n, T* a, Interrupter* interrupter) {
    CheckElementCount(n);
    const int m = FiltersFor(family).m;
    const int size = n * m;
    const std::size_t N = static_cast<std::size_t>(size);
    const Geometry g = GeometryOf(c);
    const bool toeplitz = c == Configuration::kParallel;

    if (IsBoxFamily(family)) {
        // Boxes of length hb: entry = (1/hb) ∫∫ K = crossed strings / hb.
        const double hb = 1.0 / size;
        auto entry = [&](int i, int j) {
            return CrossedStrings(g.receiver.At(i * hb), g.receiver.At((i + 1) * hb),
                                  g.source.At(j * hb), g.source.At((j + 1) * hb)) /
                   hb;
        };
        std::vector<double> diagonals;  // parallel: entry depends on j − i only
        if (toeplitz) {
            diagonals.resize(2 * N - 1);
            for (int d = 0; d < size; ++d) {
                diagonals[N - 1 + d] = entry(0, d);
                diagonals[N - 1 - d] = entry(d, 0);
            }
        }
        ProgressTask task(interrupter, "Flatland matrix", N);
        tbb::parallel_for(tbb::blocked_range<int>(0, size), [&](const tbb::blocked_range<int>& r) {
            for (int i = r.begin(); i < r.end(); ++i) {
                T* row = a + std::size_t(i) * N;
                for (int j = 0; j < size; ++j)
                    row[j] = static_cast<T>(toeplitz ? diagonals[N - 1 + j - i] : entry(i, j));
                task.Advance();
            }
        });
        return;
    }

    const int mm = m * m;
    auto put = [&](int i, int j, const double* block, bool transpose) {
        for (int p = 0; p < m; ++p)
            for (int q = 0; q < m; ++q)
                a[(std::size_t(i) * m + p) * N + std::size_t(j) * m + q] =
                    static_cast<T>(transpose ? block[q * m + p] : block[p * m + q]);
    };
    if (toeplitz) {
        // Block (i, j) depends on j − i only: 2n − 1 distinct blocks.
        std::vector<double> blocks(std::size_t(2 * n - 1) * mm);
        ProgressTask task(interrupter, "Flatland matrix", 2 * n - 1 + n);
        tbb::parallel_for(0, 2 * n - 1, [&](int k) {
            const int d = k - (n - 1);
            LegendreBlock(g, m, n, std::max(0, -d), std::max(0, d), &blocks[std::size_t(k) * mm]);
            task.Advance();
        });
        tbb::parallel_for(0, n, [&](int i) {
            for (int j = 0; j < n; ++j) put(i, j, &blocks[std::size_t(j - i + n - 1) * mm], false);
            task.Advance();
        });
        return;
    }
    // Symmetric: G_(j,b),(i,a) = G_(i,a),(j,b); compute j >= i and mirror.
    ProgressTask task(interrupter, "Flatland matrix", n);
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& r) {
        double block[kMaxM * kMaxM];
        for (int i = r.begin(); i < r.end(); ++i) {
            for (int j = i; j < n; ++j) {
                LegendreBlock(g, m, n, i, j, block);
                put(i, j, block, false);
                if (j != i) put(j, i, block, true);
            }
            task.Advance();
        }
    });
}

template void FillNodal<float>(Configuration, std::string_view, int, float*, Interrupter*);
template void FillNodal<double>(Configuration, std::string_view, int, double*, Interrupter*);

}  // namespace wavelux::flatland
