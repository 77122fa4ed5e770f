#include "radiance/brdf_table.h"

#include <algorithm>
#include <utility>

namespace wavelux {

std::size_t BrdfTable::MemoryBytes() const {
    return (value.size() + solid_angle.size() + projected.size()) * sizeof(float) +
           projected_below.size() * sizeof(double) +
           (column.size() + row_offset.size()) * sizeof(std::uint32_t) +
           (morton.size() + bin_of_morton.size()) * sizeof(std::uint16_t);
}

namespace {

// Row `in` of the table: f for light from bin `in`'s centre, per outgoing bin.
void StratifiedRow(const Brdf& brdf, int n, int in, std::vector<Rgb>& row) {
    constexpr int kSub = 2;
    const Vec3 wi = BinDirection(in, n);
    for (std::size_t out = 0; out < row.size(); ++out) {
        Rgb f;
        for (int sy = 0; sy < kSub; ++sy)
            for (int sx = 0; sx < kSub; ++sx)
                f += brdf.EvaluateGlossy(wi, BinDirection(int(out), n, sx, sy, kSub));
        row[out] = f / float(kSub * kSub);
    }
}

// The same row as bin means of the lobe's reflected power: each draw of the lobe adds
// f cosθ / pdf to the bin it lands in, and a bin's sum over draws, divided by their number and
// the bin's projected solid angle, is (1/P_bin) ∫_bin f cosθ dω. Draws at the midpoints of
// kStrata² strata of the sampling square. A row that would reflect, with the diffuse part,
// more than it receives (a lobe's albedo can grow toward grazing incidence, past the angles
// CheckEnergyConservation() tests) is scaled down to reflect 0.999 of it.
void PowerRow(const Brdf& brdf, int n, int in, const std::vector<float>& projected,
              std::vector<Rgb>& row) {
    constexpr int kStrata = 32;
    const Vec3 wi = BinDirection(in, n);
    std::fill(row.begin(), row.end(), Rgb{});
    for (int j = 0; j < kStrata; ++j) {
        for (int i = 0; i < kStrata; ++i) {
            const BrdfSample s =
                brdf.SampleGlossyLobe(wi, (i + 0.5) / kStrata, (j + 0.5) / kStrata);
            if (!s.Valid()) continue;
            const int out = LocalBin(s.wi, n);
            if (out < 0) continue;
            row[std::size_t(out)] += s.f * float(s.wi.z / s.pdf);
        }
    }
    Rgb albedo;
    for (const Rgb& r : row) albedo += r;
    albedo = albedo / float(double(kStrata) * kStrata);
    for (int c = 0; c < 3; ++c) {
        const double cap = std::max(0.0, 0.999 - brdf.diffuse()[c]);
        const double scale = albedo[c] > cap ? cap / albedo[c] : 1.0;
        for (std::size_t out = 0; out < row.size(); ++out)
            row[out][c] = float(row[out][c] * scale / (double(kStrata) * kStrata * projected[out]));
    }
}

}  // namespace

BrdfTable BuildBrdfTable(const Brdf& brdf, int n, bool sharp) {
    BrdfTable table;
    const int bins = GridBins(n);
    BinMeasures(n, table.solid_angle, table.projected);
    table.morton.resize(std::size_t(bins));
    table.bin_of_morton.resize(std::size_t(bins));
    for (int b = 0; b < bins; ++b) {
        table.morton[std::size_t(b)] = Morton(b % n, b / n);
        table.bin_of_morton[table.morton[std::size_t(b)]] = std::uint16_t(b);
    }
    table.projected_below.assign(std::size_t(bins) + 1, 0.0);
    for (int code = 0; code < bins; ++code)
        table.projected_below[std::size_t(code) + 1] =
            table.projected_below[std::size_t(code)] +
            table.projected[table.bin_of_morton[std::size_t(code)]];
    // A row keeps its largest entries and drops the smallest ones whose reflected power adds up
    // to at most kDroppedPower of the row's, but never one above kDroppedValue of the row's
    // largest f: power alone would drop whole bins of a broad lobe next to the horizon, where
    // the projected solid angle is small but the radiance is not.
    constexpr double kDroppedPower = 1e-3, kDroppedValue = 1e-2;
    std::vector<Rgb> row(static_cast<std::size_t>(bins));
    std::vector<std::pair<double, int>> order(static_cast<std::size_t>(bins));
    std::vector<char> keep(static_cast<std::size_t>(bins));
    table.row_offset.assign(1, 0);
    for (int in = 0; in < bins; ++in) {
        if (sharp)
            PowerRow(brdf, n, in, table.projected, row);
        else
            StratifiedRow(brdf, n, in, row);
        double total = 0, largest = 0;
        for (int out = 0; out < bins; ++out) {
            const Rgb& f = row[std::size_t(out)];
            largest = std::max(largest, double(f.Max()));
            const double power = f.Max() * table.projected[std::size_t(out)];
            order[std::size_t(out)] = {power, out};
            total += power;
        }
        std::sort(order.begin(), order.end());
        std::fill(keep.begin(), keep.end(), 1);
        double dropped = 0;
        for (const auto& [power, out] : order) {
            if (dropped + power > kDroppedPower * total) break;
            if (row[std::size_t(out)].Max() > kDroppedValue * largest) continue;
            dropped += power;
            keep[std::size_t(out)] = 0;
        }
        for (int out = 0; out < bins; ++out) {
            if (!keep[std::size_t(out)]) continue;
            table.column.push_back(std::uint32_t(out));
            for (int c = 0; c < 3; ++c) table.value.push_back(row[std::size_t(out)][c]);
        }
        table.row_offset.push_back(std::uint32_t(table.column.size()));
    }
    return table;
}

double TablePeak(const BrdfTable& table) {
    float peak = 0;
    for (float v : table.value) peak = std::max(peak, v);
    return peak;
}

Vec3 BinDirection(int b, int n, int sx, int sy, int sub) {
    const int i = b % n, j = b / n;
    const double u = (i + (sx + 0.5) / sub) / n, v = (j + (sy + 0.5) / sub) / n;
    return UnitSquareToHemisphere({u, v});
}

void BinMeasures(int n, std::vector<float>& solid_angle, std::vector<float>& projected) {
    const int bins = GridBins(n);
    solid_angle.assign(std::size_t(bins), 0.0f);
    projected.assign(std::size_t(bins), 0.0f);
    constexpr int kRule = 8;
    for (int b = 0; b < bins; ++b) {
        double omega = 0, cosine = 0;
        for (int sy = 0; sy < kRule; ++sy) {
            for (int sx = 0; sx < kRule; ++sx) {
                const Vec2 uv{(b % n + (sx + 0.5) / kRule) / n, (b / n + (sy + 0.5) / kRule) / n};
                const double dw =
                    UnitSquareToHemisphereJacobian(uv) / (double(n) * n) / (kRule * kRule);
                omega += dw;
                cosine += dw * UnitSquareToHemisphere(uv).z;
            }
        }
        solid_angle[std::size_t(b)] = float(omega);
        projected[std::size_t(b)] = float(cosine);
    }
}

std::uint16_t Morton(int i, int j) {
    std::uint32_t code = 0;
    for (int bit = 0; bit < 6; ++bit)
        code |= ((std::uint32_t(i) >> bit & 1u) << (2 * bit)) |
                ((std::uint32_t(j) >> bit & 1u) << (2 * bit + 1));
    return std::uint16_t(code);
}

int LocalBin(const Vec3& local, int n) {
    if (!(local.z > 0)) return -1;
    const Vec2 uv = HemisphereToUnitSquare(local);
    const int i = std::clamp(int(uv.x * n), 0, n - 1), j = std::clamp(int(uv.y * n), 0, n - 1);
    return j * n + i;
}

bool IncomingRows(const Vec3& local, int n, int rows[4], float weights[4]) {
    if (!(local.z > 0)) return false;
    const Vec2 uv = HemisphereToUnitSquare(local);
    const double x = std::clamp(uv.x * n - 0.5, 0.0, n - 1.0);
    const double y = std::clamp(uv.y * n - 0.5, 0.0, n - 1.0);
    const int i0 = std::min(int(x), n - 1), j0 = std::min(int(y), n - 1);
    const int i1 = std::min(i0 + 1, n - 1), j1 = std::min(j0 + 1, n - 1);
    const float tx = float(x - i0), ty = float(y - j0);
    rows[0] = j0 * n + i0;
    rows[1] = j0 * n + i1;
    rows[2] = j1 * n + i0;
    rows[3] = j1 * n + i1;
    weights[0] = (1 - tx) * (1 - ty);
    weights[1] = tx * (1 - ty);
    weights[2] = (1 - tx) * ty;
    weights[3] = tx * ty;
    return true;
}

bool PackIncomingRows(const Vec3& local, int n, float packed[3]) {
    int rows[4];
    float w[4];
    if (!IncomingRows(local, n, rows, w)) {
        packed[0] = -1.0f;
        packed[1] = packed[2] = 0.0f;
        return false;
    }
    // rows: (j0, i0), (j0, i1), (j1, i0), (j1, i1), i1 − i0 ∈ {0, 1}, j1 − j0 ∈ {0, 1}.
    const int step_i = rows[1] - rows[0], step_j = (rows[2] - rows[0]) / n;
    packed[0] = float(rows[0] | step_i << 12 | step_j << 13);  // exact: below 2^24
    packed[1] = w[1] + w[3];
    packed[2] = w[2] + w[3];
    return true;
}

bool UnpackIncomingRows(const float packed[3], int n, int rows[4], float weights[4]) {
    if (!(packed[0] >= 0)) return false;
    const int code = int(packed[0]);
    const int first = code & 0xfff, step_i = code >> 12 & 1, step_j = (code >> 13 & 1) * n;
    rows[0] = first;
    rows[1] = first + step_i;
    rows[2] = first + step_j;
    rows[3] = first + step_i + step_j;
    const float tx = packed[1], ty = packed[2];
    weights[0] = (1 - tx) * (1 - ty);
    weights[1] = tx * (1 - ty);
    weights[2] = (1 - tx) * ty;
    weights[3] = tx * ty;
    return true;
}

void AddPackedIncoming(const float packed[3], int n, const Rgb& irradiance, float* in) {
    int rows[4];
    float w[4];
    if (!UnpackIncomingRows(packed, n, rows, w)) return;
    for (int q = 0; q < 4; ++q)
        for (int c = 0; c < 3; ++c)
            in[std::size_t(rows[q]) * 3 + std::size_t(c)] += w[q] * irradiance[c];
}

void BinIncoming(const Vec3& local, int n, const Rgb& irradiance, float* in) {
    int rows[4];
    float w[4];
    if (!IncomingRows(local, n, rows, w)) return;
    for (int q = 0; q < 4; ++q)
        for (int c = 0; c < 3; ++c)
            in[std::size_t(rows[q]) * 3 + std::size_t(c)] += w[q] * irradiance[c];
}

}  // namespace wavelux
