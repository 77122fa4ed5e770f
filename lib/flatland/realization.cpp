// The wavelet realizations of the flatland coupling matrices (flatland/operator_matrix.h):
// one pyramid level per family, the standard and non-standard transforms and their inverses,
// the display layout, products in a realization and thresholding statistics.

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <string>

#include "basis/two_scale.h"
#include "flatland/operator_matrix.h"
#include "kernel/quadrature.h"
#include "util/check.h"
#include "util/error.h"

namespace wavelux::flatland {
namespace {

constexpr int kMaxM = 4;  // functions per element, at most (m3: 3; the f2 level: 4)

bool IsBoxFamily(std::string_view family) {
    return family == "haar" || family == "f2";
}

int Log2(int n) {
    return std::countr_zero(static_cast<unsigned>(n));
}

}  // namespace

// ---- one level of the pyramid ----------------------------------------------------------------

namespace {

enum class Op { kProject, kUnproject, kAnalyze };

// One analysis level of a family on [element 2k's M coefficients, element 2k+1's M].
//   Project:   inner products with the primal coarse φ_i and wavelets ψ_i (the synthesis
//              matrix S); for orthogonal families this is Analyze.
//   Unproject: S⁻¹ = analysisᵀ (Synthesize for orthogonal families).
//   Analyze:   expansion coefficients, TwoScaleFilters::Analyze = S⁻ᵀ.
class LevelStep {
  public:
    explicit LevelStep(std::string_view family)
        : f_(FiltersFor(family)), rotate_boxes_(family == "f2") {}
    int m() const { return f_.m; }
    bool rotate_boxes() const { return rotate_boxes_; }

    void Apply(Op op, const double* in, double* out) const {
        const int m = f_.m;
        if (op == Op::kAnalyze || (op == Op::kProject && f_.orthogonal)) {
            f_.Analyze(in, out, out + m);
        } else if (op == Op::kUnproject && f_.orthogonal) {
            f_.Synthesize(in, in + m, out);
        } else if (op == Op::kProject) {
            for (int i = 0; i < m; ++i) {
                double s = 0, d = 0;
                for (int c = 0; c < 2; ++c)
                    for (int j = 0; j < m; ++j) {
                        s += f_.H[c](i, j) * in[c * m + j];
                        d += f_.G[c](i, j) * in[c * m + j];
                    }
                out[i] = s;
                out[m + i] = d;
            }
        } else {
            for (int j = 0; j < 2 * m; ++j) {
                double s = 0;
                for (int i = 0; i < 2 * m; ++i) s += f_.analysis(i, j) * in[i];
                out[j] = s;
            }
        }
    }

    // One level on a contiguous vector of nb blocks: pairs (2k·s, 2k·s + s).
    void Step(Op op, double* v, int nb, int s) const {
        const int m = f_.m;
        double in[2 * kMaxM], out[2 * kMaxM];
        for (int b = 0; b + s < nb; b += 2 * s) {
            std::copy(v + b * m, v + (b + 1) * m, in);
            std::copy(v + (b + s) * m, v + (b + s + 1) * m, in + m);
            Apply(op, in, out);
            std::copy(out, out + m, v + b * m);
            std::copy(out + m, out + 2 * m, v + (b + s) * m);
        }
    }

    // f2: each element's two boxes (b0, b1) → its flatlet scaling coefficients
    // ((b0 + b1)/√2, (b0 − b1)/√2); orthogonal and its own inverse. Nothing for other families.
    void RotateBoxes(double* v, int nb) const {
        if (!rotate_boxes_) return;
        const double r = 1 / std::sqrt(2.0);
        for (int b = 0; b < nb; ++b) {
            const double x = v[2 * b], y = v[2 * b + 1];
            v[2 * b] = r * (x + y);
            v[2 * b + 1] = r * (x - y);
        }
    }

  private:
    const TwoScaleFilters& f_;
    bool rotate_boxes_;
};

// Indices of the functions in blocks that are multiples of s.
std::vector<int> ActiveIndices(int nb, int m, int s) {
    std::vector<int> idx;
    idx.reserve(std::size_t(nb / s) * m);
    for (int b = 0; b < nb; b += s)
        for (int q = 0; q < m; ++q) idx.push_back(b * m + q);
    return idx;
}

// Applies f(v) to every active row of a (restricted to the active columns).
template <typename T, typename F>
void RowPass(T* a, std::size_t N, const std::vector<int>& idx, const F& f, ProgressTask& task) {
    const int len = static_cast<int>(idx.size());
    tbb::parallel_for(tbb::blocked_range<int>(0, len), [&](const tbb::blocked_range<int>& r) {
        std::vector<double> v(idx.size());
        for (int k = r.begin(); k < r.end(); ++k) {
            T* row = a + std::size_t(idx[k]) * N;
            for (int c = 0; c < len; ++c) v[c] = row[idx[c]];
            f(v.data());
            for (int c = 0; c < len; ++c) row[idx[c]] = static_cast<T>(v[c]);
            task.Advance();
        }
    });
}

// Applies f(v) to every active column (restricted to the active rows), in chunks of columns
// gathered column-major so each column is contiguous.
template <typename T, typename F>
void ColumnPass(T* a, std::size_t N, const std::vector<int>& idx, const F& f, ProgressTask& task) {
    constexpr int kChunk = 16;
    const int len = static_cast<int>(idx.size());
    const int chunks = (len + kChunk - 1) / kChunk;
    tbb::parallel_for(tbb::blocked_range<int>(0, chunks), [&](const tbb::blocked_range<int>& r) {
        std::vector<double> buf(std::size_t(kChunk) * idx.size());
        for (int ch = r.begin(); ch < r.end(); ++ch) {
            const int c0 = ch * kChunk, cn = std::min(kChunk, len - c0);
            for (int k = 0; k < len; ++k) {
                const T* row = a + std::size_t(idx[k]) * N;
                for (int c = 0; c < cn; ++c) buf[std::size_t(c) * len + k] = row[idx[c0 + c]];
            }
            for (int c = 0; c < cn; ++c) f(&buf[std::size_t(c) * len]);
            for (int k = 0; k < len; ++k) {
                T* row = a + std::size_t(idx[k]) * N;
                for (int c = 0; c < cn; ++c)
                    row[idx[c0 + c]] = static_cast<T>(buf[std::size_t(c) * len + k]);
            }
            task.Advance(cn);
        }
    });
}

template <typename T>
void TransformImpl(Realization r, std::string_view family, int n, T* a, bool inverse,
                   Interrupter* interrupter) {
    if (r == Realization::kNodal) return;
    CheckElementCount(n);
    const LevelStep st(family);
    const int m = st.m(), levels = Log2(n);
    const std::size_t N = std::size_t(n) * m;
    const std::vector<int> all = ActiveIndices(n, m, 1);
    const char* phase =
        r == Realization::kStandard ? "Standard transform" : "Non-standard transform";

    if (r == Realization::kStandard) {
        ProgressTask task(interrupter, phase, 2 * N);
        auto pyramid = [&](double* v) {
            if (!inverse) {
                st.RotateBoxes(v, n);
                for (int t = 0; t < levels; ++t) st.Step(Op::kProject, v, n, 1 << t);
            } else {
                for (int t = levels - 1; t >= 0; --t) st.Step(Op::kUnproject, v, n, 1 << t);
                st.RotateBoxes(v, n);
            }
        };
        RowPass(a, N, all, pyramid, task);
        ColumnPass(a, N, all, pyramid, task);
        return;
    }

    std::uint64_t total = st.rotate_boxes() ? 2 * N : 0;
    for (int t = 0; t < levels; ++t) total += 2 * (N >> t);
    ProgressTask task(interrupter, phase, total);
    auto rotate = [&](double* v) { st.RotateBoxes(v, n); };
    auto level = [&](int t) {
        const int s = 1 << t;
        const std::vector<int> idx = ActiveIndices(n, m, s);
        const Op op = inverse ? Op::kUnproject : Op::kProject;
        auto one = [&](double* v) { st.Step(op, v, n / s, 1); };
        RowPass(a, N, idx, one, task);
        ColumnPass(a, N, idx, one, task);
    };
    if (!inverse) {
        if (st.rotate_boxes()) {
            RowPass(a, N, all, rotate, task);
            ColumnPass(a, N, all, rotate, task);
        }
        for (int t = 0; t < levels; ++t) level(t);
    } else {
        for (int t = levels - 1; t >= 0; --t) level(t);
        if (st.rotate_boxes()) {
            RowPass(a, N, all, rotate, task);
            ColumnPass(a, N, all, rotate, task);
        }
    }
}

// The coordinates of a nodal vector x in realization r: one vector for nodal and standard,
// for non-standard the vector after each level t (entries of level t multiply level t's).
std::vector<std::vector<double>> VectorLevels(Realization r, const LevelStep& st, int n,
                                              const std::vector<double>& x) {
    if (r == Realization::kNodal) return {x};
    std::vector<double> v = x;
    std::vector<std::vector<double>> out;
    st.RotateBoxes(v.data(), n);
    const int levels = Log2(n);
    for (int t = 0; t < levels; ++t) {
        st.Step(Op::kAnalyze, v.data(), n, 1 << t);
        if (r == Realization::kNonStandard) out.push_back(v);
    }
    if (r == Realization::kStandard) out.push_back(std::move(v));
    return out;
}

// Inverse of the output side: per-level products (as VectorLevels) → nodal coefficients.
std::vector<double> BackToNodal(Realization r, const LevelStep& st, int n,
                                const std::vector<std::vector<double>>& acc) {
    if (r == Realization::kNodal) return acc[0];
    const int levels = Log2(n);
    std::vector<double> y = acc.back();
    for (int t = levels - 1; t >= 0; --t) {
        if (r == Realization::kNonStandard && t != levels - 1)
            for (std::size_t k = 0; k < y.size(); ++k) y[k] += acc[std::size_t(t)][k];
        st.Step(Op::kUnproject, y.data(), n, 1 << t);
    }
    st.RotateBoxes(y.data(), n);
    return y;
}

// Level of the non-standard entry in blocks (bi, bj): the last level t that touched it, the
// smallest power of two dividing either index (both 0: the coarsest level).
inline int EntryLevel(int ti, int tj, int levels) {
    return std::min({ti, tj, levels - 1});
}

std::vector<int> BlockLevels(Realization r, int n, int m) {
    std::vector<int> t(std::size_t(n) * m, 0);
    if (r != Realization::kNonStandard) return t;
    const int levels = Log2(n);
    for (int b = 0; b < n; ++b)
        for (int q = 0; q < m; ++q)
            t[std::size_t(b) * m + q] = b == 0 ? levels : std::countr_zero(unsigned(b));
    return t;
}

// One pass over the realized matrix: products with x per level (acc[0]) and, for every
// absolute threshold tau_k, the products of the dropped entries (acc[1 + k]); kept counts.
template <typename T>
void Accumulate(Realization r, int n, int m, const T* a, const std::vector<std::vector<double>>& xl,
                std::span<const double> tau, std::vector<std::vector<std::vector<double>>>& acc,
                std::vector<std::uint64_t>& kept, Interrupter* interrupter) {
    const int size = n * m, levels = static_cast<int>(xl.size());
    const std::size_t K = tau.size();
    const std::vector<int> tl = BlockLevels(r, n, m);
    acc.assign(K + 1, std::vector<std::vector<double>>(std::size_t(levels),
                                                       std::vector<double>(size, 0.0)));
    std::vector<std::uint64_t> row_kept(std::size_t(size) * K, 0);
    ProgressTask task(interrupter, "Thresholding", std::uint64_t(size));
    tbb::parallel_for(tbb::blocked_range<int>(0, size), [&](const tbb::blocked_range<int>& rg) {
        std::vector<double> local((K + 1) * std::size_t(levels));
        for (int i = rg.begin(); i < rg.end(); ++i) {
            std::fill(local.begin(), local.end(), 0.0);
            std::uint64_t* kr = row_kept.data() + std::size_t(i) * K;  // K may be 0
            const T* row = a + std::size_t(i) * size;
            const int ti = tl[std::size_t(i)];
            for (int j = 0; j < size; ++j) {
                const double v = row[j];
                const int t = levels == 1 ? 0 : EntryLevel(ti, tl[std::size_t(j)], levels);
                const double p = v * xl[std::size_t(t)][std::size_t(j)];
                local[std::size_t(t)] += p;
                const double av = std::abs(v);
                for (std::size_t k = 0; k < K; ++k) {
                    if (av > tau[k])
                        ++kr[k];
                    else
                        local[(k + 1) * levels + t] += p;
                }
            }
            for (std::size_t k = 0; k <= K; ++k)
                for (int t = 0; t < levels; ++t)
                    acc[k][std::size_t(t)][std::size_t(i)] = local[k * levels + t];
            task.Advance();
        }
    });
    kept.assign(K, 0);
    for (int i = 0; i < size; ++i)
        for (std::size_t k = 0; k < K; ++k) kept[k] += row_kept[std::size_t(i) * K + k];
}

double Norm(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x * x;
    return std::sqrt(s);
}

}  // namespace

template <typename T>
void Transform(Realization r, std::string_view family, int n, T* a, Interrupter* interrupter) {
    TransformImpl(r, family, n, a, false, interrupter);
}

template <typename T>
void InverseTransform(Realization r, std::string_view family, int n, T* a,
                      Interrupter* interrupter) {
    TransformImpl(r, family, n, a, true, interrupter);
}

std::vector<double> RealizedMatrix(Configuration c, std::string_view family, int n, Realization r,
                                   Interrupter* interrupter) {
    const std::size_t N = std::size_t(NodalSize(family, n));
    std::vector<double> a(N * N);
    FillNodal(c, family, n, a.data(), interrupter);
    Transform(r, family, n, a.data(), interrupter);
    return a;
}

std::vector<double> PyramidLayout(const std::vector<double>& a, std::string_view family, int n,
                                  Realization r) {
    CheckElementCount(n);
    const int m = FiltersFor(family).m, levels = Log2(n);
    const std::size_t N = std::size_t(n) * m;
    WAVELUX_CHECK(a.size() == N * N);
    if (r == Realization::kNodal) return a;
    auto ctz = [&](int b) { return b == 0 ? levels : std::countr_zero(unsigned(b)); };
    // Standard, per axis: block b = 0 is φ_0; otherwise the wavelet of level
    // l = L − 1 − ctz(b), index b >> (ctz(b) + 1), at 2^l + index.
    auto standard = [&](int b) {
        if (b == 0) return 0;
        const int s = ctz(b);
        return (1 << (levels - 1 - s)) + (b >> (s + 1));
    };
    std::vector<double> out(N * N);
    for (int bi = 0; bi < n; ++bi)
        for (int bj = 0; bj < n; ++bj) {
            int pi, pj;
            if (r == Realization::kStandard) {
                pi = standard(bi);
                pj = standard(bj);
            } else {
                // Non-standard: entry of level t; per axis a wavelet (odd multiple of 2^t) at
                // 2^l + index, a coarse function at its index, l = L − 1 − t.
                const int t = EntryLevel(ctz(bi), ctz(bj), levels), l = levels - 1 - t;
                auto place = [&](int b) {
                    return ctz(b) == t ? (1 << l) + (b >> (t + 1)) : (b >> (t + 1));
                };
                pi = place(bi);
                pj = place(bj);
            }
            for (int p = 0; p < m; ++p)
                for (int q = 0; q < m; ++q)
                    out[(std::size_t(pi) * m + p) * N + std::size_t(pj) * m + q] =
                        a[(std::size_t(bi) * m + p) * N + std::size_t(bj) * m + q];
        }
    return out;
}

// ---- test vector, products, thresholds ------------------------------------------------------

double TestRadiosity(double t) {
    const double z = (t - 0.3) / 0.1;
    return 1 + 4 * std::exp(-z * z);
}

std::vector<double> ProjectNodal(std::string_view family, int n,
                                 const std::function<double(double)>& f) {
    CheckElementCount(n);
    const int m = FiltersFor(family).m, size = n * m;
    const GaussRule& g = GaussLegendre(8);
    std::vector<double> x(static_cast<std::size_t>(size));
    if (IsBoxFamily(family)) {
        const double hb = 1.0 / size;
        for (int i = 0; i < size; ++i) {
            double s = 0;
            for (int q = 0; q < g.n; ++q) s += g.w[q] * f((i + g.x[q]) * hb);
            x[std::size_t(i)] = std::sqrt(hb) * s;  // ⟨f, 1/√hb⟩ = (1/√hb) · hb · mean
        }
        return x;
    }
    const double h = 1.0 / n;
    for (int e = 0; e < n; ++e)
        for (int k = 0; k < m; ++k) {
            double s = 0;
            for (int q = 0; q < g.n; ++q) s += g.w[q] * f((e + g.x[q]) * h) * Legendre01(k, g.x[q]);
            x[std::size_t(e) * m + k] = std::sqrt(h) * s;
        }
    return x;
}

template <typename T>
std::vector<double> ApplyRealized(Realization r, std::string_view family, int n, const T* a,
                                  const std::vector<double>& x) {
    CheckElementCount(n);
    const LevelStep st(family);
    WAVELUX_CHECK(x.size() == std::size_t(n) * st.m());
    const auto xl = VectorLevels(r, st, n, x);
    std::vector<std::vector<std::vector<double>>> acc;
    std::vector<std::uint64_t> kept;
    Accumulate(r, n, st.m(), a, xl, {}, acc, kept, nullptr);
    return BackToNodal(r, st, n, acc[0]);
}

template <typename T>
RealizationSparsity Threshold(Realization r, std::string_view family, int n, const T* a,
                              std::span<const double> eps, const std::vector<double>& x,
                              Interrupter* interrupter) {
    CheckElementCount(n);
    const LevelStep st(family);
    const std::size_t N = std::size_t(n) * st.m();
    WAVELUX_CHECK(x.size() == N);
    RealizationSparsity out;
    out.realization = r;
    std::vector<double> row_max(N, 0.0);
    tbb::parallel_for(std::size_t(0), N, [&](std::size_t i) {
        double mx = 0;
        for (std::size_t j = 0; j < N; ++j) mx = std::max(mx, double(std::abs(a[i * N + j])));
        row_max[i] = mx;
    });
    out.max_abs = *std::max_element(row_max.begin(), row_max.end());
    std::vector<double> tau;
    for (double e : eps) tau.push_back(e * out.max_abs);
    const auto xl = VectorLevels(r, st, n, x);
    std::vector<std::vector<std::vector<double>>> acc;
    std::vector<std::uint64_t> kept;
    Accumulate(r, n, st.m(), a, xl, tau, acc, kept, interrupter);
    const double norm_y = Norm(BackToNodal(r, st, n, acc[0]));
    for (std::size_t k = 0; k < eps.size(); ++k) {
        const double err = Norm(BackToNodal(r, st, n, acc[k + 1]));
        out.thresholds.push_back({eps[k], kept[k], norm_y > 0 ? err / norm_y : 0.0});
    }
    return out;
}

SparsityRow MeasureSparsity(Configuration c, std::string_view family, int n,
                            std::span<const double> eps, Interrupter* interrupter) {
    CheckElementCount(n);
    for (double e : eps)
        if (!(e > 0 && e < 1))
            throw SettingsError(fmt::format("eps must lie in (0, 1) (got {})", e));
    const auto start = std::chrono::steady_clock::now();
    const std::size_t N = std::size_t(NodalSize(family, n));
    SparsityRow row;
    row.n = n;
    row.size = static_cast<int>(N);
    row.entries = N * N;
    const std::vector<double> x = ProjectNodal(family, n, TestRadiosity);
    std::vector<float> a(N * N);
    for (std::size_t k = 0; k < kRealizations.size(); ++k) {
        const Realization r = kRealizations[k];
        if (r != Realization::kStandard) FillNodal(c, family, n, a.data(), interrupter);
        Transform(r, family, n, a.data(), interrupter);
        row.realizations[k] = Threshold(r, family, n, a.data(), eps, x, interrupter);
    }
    row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return row;
}

double GrowthExponent(std::span<const double> x, std::span<const double> y) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int count = 0;
    for (std::size_t k = 0; k < std::min(x.size(), y.size()); ++k) {
        if (!(x[k] > 0) || !(y[k] > 0)) continue;
        const double lx = std::log(x[k]), ly = std::log(y[k]);
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
        ++count;
    }
    if (count < 2) return 0;
    const double den = count * sxx - sx * sx;
    return den > 0 ? (count * sxy - sx * sy) / den : 0;
}

#define WAVELUX_FLATLAND_INSTANTIATE(T)                                                            \
    template void Transform<T>(Realization, std::string_view, int, T*, Interrupter*);              \
    template void InverseTransform<T>(Realization, std::string_view, int, T*, Interrupter*);       \
    template std::vector<double> ApplyRealized<T>(Realization, std::string_view, int, const T*,    \
                                                  const std::vector<double>&);                     \
    template RealizationSparsity Threshold<T>(Realization, std::string_view, int, const T*,        \
                                              std::span<const double>, const std::vector<double>&, \
                                              Interrupter*);
WAVELUX_FLATLAND_INSTANTIATE(float)
WAVELUX_FLATLAND_INSTANTIATE(double)
#undef WAVELUX_FLATLAND_INSTANTIATE

}  // namespace wavelux::flatland
