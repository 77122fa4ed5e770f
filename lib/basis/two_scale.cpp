#include "basis/two_scale.h"

#include <Eigen/Dense>

#include <cmath>
#include <functional>
#include <string>

#include "kernel/quadrature.h"
#include "util/check.h"
#include "util/error.h"

namespace wavelux {

double Legendre01(int k, double x) {
    const double t = 2 * x - 1;
    switch (k) {
        case 0:
            return 1.0;
        case 1:
            return std::sqrt(3.0) * t;
        case 2:
            return std::sqrt(5.0) * 0.5 * (3 * t * t - 1);
        case 3:
            return std::sqrt(7.0) * 0.5 * (5 * t * t * t - 3 * t);
        default:
            return 0.0;
    }
}

namespace {

using Scalar1D = std::function<double(int, double)>;

// ∫_0^1 f(x) dx for f polynomial on each quarter of [0,1] (composite Gauss, exact to degree 11).
double IntegrateQuarters(const std::function<double(double)>& f) {
    const GaussRule& g = GaussLegendre(6);
    double sum = 0;
    for (int q = 0; q < 4; ++q)
        for (int i = 0; i < g.n; ++i) sum += 0.25 * g.w[i] * f(0.25 * (q + g.x[i]));
    return sum;
}

// The fine basis function e_(c,j)(x) = √2 φ_j(2x − c) on half c.
double Fine(const Scalar1D& phi, int c, int j, double x) {
    const double t = 2 * x - c;
    if (t < 0 || t >= 1) return 0;
    return std::sqrt(2.0) * phi(j, t);
}

TwoScaleFilters Build(std::string_view family, int m, Scalar1D phi) {
    TwoScaleFilters f;
    f.family = family;
    f.m = m;
    f.flatlet = family == "f2";
    const int n = 2 * m;
    // Scaling functions in the fine basis (rows of [H0 H1]).
    Eigen::MatrixXd S(m, n);
    for (int i = 0; i < m; ++i)
        for (int c = 0; c < 2; ++c)
            for (int j = 0; j < m; ++j)
                S(i, c * m + j) =
                    IntegrateQuarters([&](double x) { return phi(i, x) * Fine(phi, c, j, x); });
    // Moments ⟨e_(c,j), x^k⟩ of the fine basis functions.
    auto moments = [&](int k) {
        Eigen::VectorXd mu(n);
        for (int c = 0; c < 2; ++c)
            for (int j = 0; j < m; ++j)
                mu(c * m + j) = IntegrateQuarters(
                    [&](double x) { return std::pow(x, k) * Fine(phi, c, j, x); });
        return mu;
    };
    // W = fine functions with vanishing moments 0..m−1: the null space of those moment rows.
    Eigen::MatrixXd low(m, n);
    for (int k = 0; k < m; ++k) low.row(k) = moments(k).transpose();
    Eigen::FullPivLU<Eigen::MatrixXd> lu(low);
    Eigen::MatrixXd null = lu.kernel();  // n × m
    WAVELUX_CHECK(null.cols() == m);
    // Orthonormal basis of W (the fine basis is orthonormal, so Euclidean = L²).
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(null);
    const Eigen::MatrixXd W = qr.householderQ() * Eigen::MatrixXd::Identity(n, m);
    // ψ_k: in W, orthogonal to ψ_0..ψ_(k−1) and to x^m .. x^(2m−2−k); m−1 constraints in an
    // m-dimensional space leave one direction.
    Eigen::MatrixXd psi(m, n);
    for (int k = 0; k < m; ++k) {
        Eigen::MatrixXd constraints(m - 1, m);
        int row = 0;
        for (int p = 0; p < k; ++p)
            constraints.row(row++) = (W.transpose() * psi.row(p).transpose()).transpose();
        for (int e = m; e <= 2 * m - 2 - k; ++e)
            constraints.row(row++) = (W.transpose() * moments(e)).transpose();
        Eigen::VectorXd alpha;
        if (m == 1) {
            alpha = Eigen::VectorXd::Ones(1);
        } else {
            Eigen::JacobiSVD<Eigen::MatrixXd> svd(constraints, Eigen::ComputeFullV);
            alpha = svd.matrixV().col(m - 1);
        }
        Eigen::VectorXd v = W * alpha;
        v.normalize();
        // Deterministic sign: ψ_k is positive just right of 0.
        double at0 = 0;
        for (int j = 0; j < m; ++j) at0 += v(j) * Fine(phi, 0, j, 1e-6);
        if (at0 < 0) v = -v;
        psi.row(k) = v.transpose();
    }
    for (int c = 0; c < 2; ++c) {
        f.H[c] = SmallMatrix(m, m);
        f.G[c] = SmallMatrix(m, m);
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < m; ++j) {
                f.H[c](i, j) = S(i, c * m + j);
                f.G[c](i, j) = psi(i, c * m + j);
            }
    }
    Eigen::MatrixXd synthesis(n, n);  // rows: φ_0..φ_(m−1), ψ_0..ψ_(m−1) in the fine basis
    synthesis << S, psi;
    f.orthogonal = (S * psi.transpose()).cwiseAbs().maxCoeff() < 1e-10;
    // fine = synthesisᵀ · [s; d]  ⇒  [s; d] = synthesis⁻ᵀ · fine.
    const Eigen::MatrixXd analysis = synthesis.transpose().inverse();
    f.analysis = SmallMatrix(n, n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) f.analysis(i, j) = analysis(i, j);
    return f;
}

double FlatletScaling(int i, double x) {
    if (i == 0) return 1.0;
    return x < 0.5 ? 1.0 : -1.0;
}

}  // namespace

double TwoScaleFilters::Scaling(int i, double x) const {
    if (x < 0 || x > 1) return 0;
    if (flatlet) return FlatletScaling(i, x);
    return Legendre01(i, x);
}

double TwoScaleFilters::Wavelet(int i, double x) const {
    if (x < 0 || x > 1) return 0;
    const int c = x < 0.5 ? 0 : 1;
    const double t = std::min(2 * x - c, 1.0);
    double sum = 0;
    for (int j = 0; j < m; ++j) sum += G[c](i, j) * std::sqrt(2.0) * Scaling(j, t);
    return sum;
}

void TwoScaleFilters::Analyze(const double* fine, double* coarse, double* detail) const {
    const int n = 2 * m;
    for (int i = 0; i < n; ++i) {
        double acc = 0;
        for (int j = 0; j < n; ++j) acc += analysis(i, j) * fine[j];
        (i < m ? coarse[i] : detail[i - m]) = acc;
    }
}

void TwoScaleFilters::Synthesize(const double* coarse, const double* detail, double* fine) const {
    for (int c = 0; c < 2; ++c)
        for (int j = 0; j < m; ++j) {
            double acc = 0;
            for (int i = 0; i < m; ++i) acc += H[c](i, j) * coarse[i] + G[c](i, j) * detail[i];
            fine[c * m + j] = acc;
        }
}

const TwoScaleFilters& FiltersFor(std::string_view family) {
    static const TwoScaleFilters haar = Build("haar", 1, Legendre01);
    static const TwoScaleFilters m2 = Build("m2", 2, Legendre01);
    static const TwoScaleFilters m3 = Build("m3", 3, Legendre01);
    static const TwoScaleFilters f2 = Build("f2", 2, FlatletScaling);
    if (family == "haar") return haar;
    if (family == "m2") return m2;
    if (family == "m3") return m3;
    if (family == "f2") return f2;
    throw SettingsError("unknown wavelet family '" + std::string(family) +
                        "' (available: haar, f2, m2, m3)");
}

}  // namespace wavelux
