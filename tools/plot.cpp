#include "plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/png.h"
#include "util/error.h"

namespace wavelux::tools {
namespace {

// ---- font -----------------------------------------------------------------------------------

// 5×7 glyphs, one byte per row from the top, bit 4 the leftmost column.
struct Glyph {
    char32_t code;
    std::uint8_t rows[7];
};

constexpr Glyph kGlyphs[] = {
    {U' ', {0, 0, 0, 0, 0, 0, 0}},
    {U'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {U'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {U'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {U'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {U'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {U'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {U'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {U'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {U'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {U'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {U'A', {0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11}},
    {U'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {U'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {U'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {U'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {U'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {U'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
    {U'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {U'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {U'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {U'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
    {U'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {U'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {U'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {U'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {U'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {U'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
    {U'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {U'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {U'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {U'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {U'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {U'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
    {U'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {U'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}},
    {U'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {U'a', {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F}},
    {U'b', {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E}},
    {U'c', {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E}},
    {U'd', {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F}},
    {U'e', {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E}},
    {U'f', {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08}},
    {U'g', {0x00, 0x00, 0x0F, 0x11, 0x0F, 0x01, 0x0E}},
    {U'h', {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11}},
    {U'i', {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E}},
    {U'j', {0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0C}},
    {U'k', {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}},
    {U'l', {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {U'm', {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}},
    {U'n', {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11}},
    {U'o', {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E}},
    {U'p', {0x00, 0x00, 0x1E, 0x11, 0x1E, 0x10, 0x10}},
    {U'q', {0x00, 0x00, 0x0D, 0x13, 0x0F, 0x01, 0x01}},
    {U'r', {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10}},
    {U's', {0x00, 0x00, 0x0E, 0x10, 0x0E, 0x01, 0x1E}},
    {U't', {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06}},
    {U'u', {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D}},
    {U'v', {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {U'w', {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A}},
    {U'x', {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11}},
    {U'y', {0x00, 0x00, 0x11, 0x11, 0x0F, 0x01, 0x0E}},
    {U'z', {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F}},
    {U'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
    {U',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}},
    {U'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {U'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}},
    {U'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {U')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {U'[', {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E}},
    {U']', {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E}},
    {U'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
    {U':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
    {U'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
    {U'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {U'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
    {U'*', {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}},
    {U'<', {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}},
    {U'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}},
    {U'|', {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {U'#', {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A}},
    {U'!', {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04}},
    {U'?', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}},
    {U'\'', {0x0C, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00}},
    {U'"', {0x0A, 0x0A, 0x00, 0x00, 0x00, 0x00, 0x00}},
    {U'^', {0x04, 0x0A, 0x11, 0x00, 0x00, 0x00, 0x00}},
    {U'~', {0x00, 0x00, 0x08, 0x15, 0x02, 0x00, 0x00}},
    {U'\u03B5', {0x00, 0x00, 0x0E, 0x10, 0x0C, 0x10, 0x0E}},  // ε
    {U'\u00B2', {0x0C, 0x02, 0x04, 0x0E, 0x00, 0x00, 0x00}},  // ²
    {U'\u00D7', {0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x00}},  // ×
};

const Glyph& FindGlyph(char32_t c) {
    for (const Glyph& g : kGlyphs)
        if (g.code == c) return g;
    for (const Glyph& g : kGlyphs)
        if (g.code == U'?') return g;
    return kGlyphs[0];
}

// Code points of UTF-8 text (one- to three-byte sequences; anything malformed becomes '?').
std::u32string DecodeUtf8(const std::string& s) {
    std::u32string out;
    for (std::size_t i = 0; i < s.size();) {
        const auto b = std::uint8_t(s[i]);
        int extra = 0;
        char32_t c = b;
        if (b >= 0xE0 && b < 0xF0) {
            extra = 2;
            c = b & 0x0F;
        } else if (b >= 0xC0 && b < 0xE0) {
            extra = 1;
            c = b & 0x1F;
        } else if (b >= 0x80) {
            out.push_back(U'?');
            ++i;
            continue;
        }
        if (i + std::size_t(extra) >= s.size()) {
            out.push_back(U'?');
            break;
        }
        bool ok = true;
        for (int k = 1; k <= extra; ++k) {
            const auto cb = std::uint8_t(s[i + std::size_t(k)]);
            if ((cb & 0xC0) != 0x80) ok = false;
            c = (c << 6) | (cb & 0x3F);
        }
        out.push_back(ok ? c : U'?');
        i += std::size_t(extra) + 1;
    }
    return out;
}

constexpr int kGlyphAdvance = 6;  // 5 columns + 1 gap

// ---- canvas ---------------------------------------------------------------------------------

struct Rect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive
};

class Canvas {
  public:
    Canvas(int w, int h) : w_(w), h_(h), px_(std::size_t(w) * std::size_t(h), {255, 255, 255}) {
        clip_ = {0, 0, w - 1, h - 1};
    }
    void SetClip(const Rect& r) { clip_ = r; }
    void ResetClip() { clip_ = {0, 0, w_ - 1, h_ - 1}; }

    void Set(int x, int y, const PlotColor& c) {
        if (x < clip_.x0 || x > clip_.x1 || y < clip_.y0 || y > clip_.y1) return;
        px_[std::size_t(y) * std::size_t(w_) + std::size_t(x)] = c;
    }
    void FillRect(int x0, int y0, int x1, int y1, const PlotColor& c) {
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) Set(x, y, c);
    }
    void Disc(int cx, int cy, int r, const PlotColor& c) {
        for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx)
                if (dx * dx + dy * dy <= r * r + r) Set(cx + dx, cy + dy, c);
    }
    // A line of about 2r+1 pixels width (r = 0: one pixel).
    void Line(double x0, double y0, double x1, double y1, const PlotColor& c, int r) {
        const double len = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
        const int steps = std::max(1, int(std::ceil(len)));
        for (int i = 0; i <= steps; ++i) {
            const double t = double(i) / steps;
            const int x = int(std::lround(x0 + t * (x1 - x0)));
            const int y = int(std::lround(y0 + t * (y1 - y0)));
            if (r == 0)
                Set(x, y, c);
            else
                Disc(x, y, r, c);
        }
    }
    void Marker(int cx, int cy, PlotMarker m, const PlotColor& c) {
        constexpr int r = 4;
        switch (m) {
            case PlotMarker::None:
                return;
            case PlotMarker::Circle:
                Disc(cx, cy, r, c);
                return;
            case PlotMarker::Square:
                FillRect(cx - r + 1, cy - r + 1, cx + r - 1, cy + r - 1, c);
                return;
            case PlotMarker::Diamond:
                for (int dy = -r - 1; dy <= r + 1; ++dy)
                    for (int dx = -r - 1; dx <= r + 1; ++dx)
                        if (std::abs(dx) + std::abs(dy) <= r + 1) Set(cx + dx, cy + dy, c);
                return;
            case PlotMarker::Triangle:
                for (int dy = -r; dy <= r; ++dy) {
                    const int half = (dy + r) * (r + 1) / (2 * r);  // 0 at the apex
                    for (int dx = -half; dx <= half; ++dx) Set(cx + dx, cy + dy, c);
                }
                return;
        }
    }
    // Text with its top-left corner at (x, y); `vertical` runs it upward from (x, y) = its
    // bottom-left corner, glyph tops to the left (a y-axis label).
    void Text(int x, int y, const std::string& text, int scale, const PlotColor& c,
              bool vertical = false) {
        const std::u32string codes = DecodeUtf8(text);
        for (std::size_t k = 0; k < codes.size(); ++k) {
            const Glyph& g = FindGlyph(codes[k]);
            for (int row = 0; row < 7; ++row)
                for (int col = 0; col < 5; ++col) {
                    if (!(g.rows[row] & (0x10 >> col))) continue;
                    const int u = (int(k) * kGlyphAdvance + col) * scale;
                    const int v = row * scale;
                    for (int sy = 0; sy < scale; ++sy)
                        for (int sx = 0; sx < scale; ++sx) {
                            if (vertical)
                                Set(x + v + sy, y - (u + sx), c);
                            else
                                Set(x + u + sx, y + v + sy, c);
                        }
                }
        }
    }

    Image ToImage() const {
        // Linear values whose sRGB encoding is the 8-bit colour again.
        float table[256];
        for (int i = 0; i < 256; ++i) {
            const double s = i / 255.0;
            table[i] = float(s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4));
        }
        Image img(w_, h_);
        for (std::size_t i = 0; i < px_.size(); ++i)
            img.pixels[i] = Rgb(table[px_[i][0]], table[px_[i][1]], table[px_[i][2]]);
        return img;
    }

  private:
    int w_, h_;
    std::vector<PlotColor> px_;
    Rect clip_;
};

// ---- axes -----------------------------------------------------------------------------------

struct Axis {
    bool log = true;
    double lo = 0, hi = 1;      // in axis space (log10 of the value on a log axis)
    std::vector<double> major;  // values
    std::vector<double> minor;  // values (log axes: the 2…9 multiples between decades)

    double ToAxis(double v) const { return log ? std::log10(v) : v; }
    double Fraction(double v) const { return (ToAxis(v) - lo) / (hi - lo); }
};

bool Usable(double v, bool log) {
    return std::isfinite(v) && (!log || v > 0);
}

// Round values (1, 2 or 5 × 10^n apart) in [lo, hi], about four to eight of them.
std::vector<double> LinearTicks(double lo, double hi) {
    std::vector<double> ticks;
    const double raw = (hi - lo) / 6.0;
    if (!(raw > 0)) return ticks;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    double step = 10 * p;
    for (double m : {1.0, 2.0, 5.0})
        if (m * p >= raw) {
            step = m * p;
            break;
        }
    for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
        ticks.push_back(std::abs(v) < 1e-9 * step ? 0.0 : v);
    return ticks;
}

Axis MakeAxis(const std::vector<double>& values, bool log) {
    Axis a;
    a.log = log;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (double v : values) {
        if (!Usable(v, log)) continue;
        lo = std::min(lo, a.ToAxis(v));
        hi = std::max(hi, a.ToAxis(v));
    }
    if (!(lo <= hi)) {  // no usable point: 1 … 10 on a log axis, 0 … 1 otherwise
        lo = 0;
        hi = 1;
    }
    if (hi - lo < 1e-9 * std::max(1.0, std::abs(hi))) {
        const double pad = log ? 0.5 : std::max(0.5, 0.1 * std::abs(hi));
        lo -= pad;
        hi += pad;
    } else {
        const double pad = 0.06 * (hi - lo);
        lo -= pad;
        hi += pad;
    }
    a.lo = lo;
    a.hi = hi;

    if (log) {
        const int d0 = int(std::floor(lo)), d1 = int(std::ceil(hi));
        auto in = [&](double v) { return std::log10(v) >= lo && std::log10(v) <= hi; };
        // Decades, or 1-2-5, or every multiple when the range is under a decade or two.
        const std::vector<std::vector<int>> sets = {{1}, {1, 2, 5}, {1, 2, 3, 4, 5, 6, 7, 8, 9}};
        for (const auto& set : sets) {
            a.major.clear();
            for (int d = d0; d <= d1; ++d)
                for (int m : set) {
                    const double v = m * std::pow(10.0, d);
                    if (in(v)) a.major.push_back(v);
                }
            if (a.major.size() >= 3) break;
        }
        // Under a decade or so: evenly spaced round values instead.
        if (a.major.size() < 2) a.major = LinearTicks(std::pow(10.0, lo), std::pow(10.0, hi));
        // Thin out crowded decades: keep every n-th decade.
        if (a.major.size() > 8) {
            const int step = int(std::ceil(double(a.major.size()) / 8.0));
            std::vector<double> kept;
            for (double v : a.major) {
                const int d = int(std::lround(std::log10(v)));
                if (((d % step) + step) % step == 0) kept.push_back(v);
            }
            a.major = kept;
        }
        if (hi - lo <= 12)
            for (int d = d0; d <= d1; ++d)
                for (int m = 2; m <= 9; ++m) {
                    const double v = m * std::pow(10.0, d);
                    if (in(v)) a.minor.push_back(v);
                }
    } else {
        a.major = LinearTicks(lo, hi);
    }
    return a;
}

}  // namespace

PlotColor PlotPaletteColor(std::size_t index) {
    static constexpr PlotColor kPalette[] = {{31, 119, 180}, {255, 127, 14},  {44, 160, 44},
                                             {214, 39, 40},  {148, 103, 189}, {140, 86, 75}};
    return kPalette[index % std::size(kPalette)];
}

PlotMarker PlotPaletteMarker(std::size_t index) {
    static constexpr PlotMarker kMarkers[] = {PlotMarker::Circle, PlotMarker::Square,
                                              PlotMarker::Diamond, PlotMarker::Triangle};
    return kMarkers[index % std::size(kMarkers)];
}

int PlotTextWidth(const std::string& text, int scale) {
    const std::size_t n = DecodeUtf8(text).size();
    return n == 0 ? 0 : (int(n) * kGlyphAdvance - 1) * scale;
}

std::string PlotTickLabel(double v) {
    if (v == 0) return "0";
    const double a = std::abs(v);
    if (a >= 1e-3 && a < 1e5) return fmt::format("{:g}", v);
    // The fewest significant digits that give the value back, in short exponent form:
    // 2e-05 → 2e-5, 3.1e+05 → 3.1e5.
    std::string s;
    for (int digits = 1; digits <= 6; ++digits) {
        s = fmt::format("{:.{}e}", v, digits - 1);
        if (std::abs(std::stod(s) - v) <= 1e-9 * a) break;
    }
    const auto e = s.find('e');
    std::string mant = s.substr(0, e), exp = s.substr(e + 1);
    bool neg = false;
    if (!exp.empty() && (exp[0] == '+' || exp[0] == '-')) {
        neg = exp[0] == '-';
        exp = exp.substr(1);
    }
    while (exp.size() > 1 && exp[0] == '0') exp = exp.substr(1);
    return mant + "e" + (neg ? "-" : "") + exp;
}

Image RenderPlot(const PlotSpec& spec) {
    if (spec.width < 200 || spec.height < 150 || spec.width > 8192 || spec.height > 8192)
        throw SettingsError(
            fmt::format("plot size {}x{} is outside 200x150 … 8192x8192", spec.width, spec.height));
    constexpr int kScale = 2;  // font scale
    constexpr int kCharH = 7 * kScale;
    const PlotColor black{0, 0, 0}, grid{225, 225, 225}, frame{90, 90, 90};

    std::vector<double> xs, ys;
    for (const PlotSeries& s : spec.series)
        for (const PlotPoint& p : s.points)
            if (Usable(p.x, spec.log_x) && Usable(p.y, spec.log_y)) {
                xs.push_back(p.x);
                ys.push_back(p.y);
            }
    const Axis ax = MakeAxis(xs, spec.log_x);
    const Axis ay = MakeAxis(ys, spec.log_y);

    int y_tick_w = 0;
    for (double v : ay.major)
        y_tick_w = std::max(y_tick_w, PlotTextWidth(PlotTickLabel(v), kScale));
    const int left = 12 + (spec.y_label.empty() ? 0 : kCharH + 12) + y_tick_w + 10;
    const int right = 24;
    const int top = spec.title.empty() ? 20 : 20 + kCharH + 14;
    const int bottom = 10 + kCharH + 12 + (spec.x_label.empty() ? 0 : kCharH + 12);
    const Rect area{left, top, spec.width - right, spec.height - bottom};

    Canvas c(spec.width, spec.height);
    auto px = [&](double x) { return area.x0 + ax.Fraction(x) * (area.x1 - area.x0); };
    auto py = [&](double y) { return area.y1 - ay.Fraction(y) * (area.y1 - area.y0); };

    // Grid and ticks. Tick labels are placed by priority (decades, then 2 and 5 multiples,
    // then the rest) and left out where they would overlap one already placed.
    auto by_priority = [](const Axis& a) {
        std::vector<std::pair<int, double>> order;
        for (double v : a.major) {
            int prio = 0;
            if (a.log) {
                const double m = v / std::pow(10.0, std::floor(std::log10(v) + 1e-9));
                auto near = [&](double t) { return std::abs(m - t) < 1e-6 * t; };
                prio = near(1) || near(10) ? 0 : (near(2) || near(5) ? 1 : 2);
            }
            order.emplace_back(prio, v);
        }
        std::stable_sort(order.begin(), order.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
        return order;
    };
    std::vector<std::pair<int, int>> placed;  // label extents along the axis
    auto free_span = [&](int a, int b) {
        for (const auto& [p, q] : placed)
            if (a < q + 10 && b > p - 10) return false;
        return true;
    };
    for (double v : ax.major) {
        const int x = int(std::lround(px(v)));
        c.Line(x, area.y0, x, area.y1, grid, 0);
        c.Line(x, area.y1, x, area.y1 + 5, frame, 0);
    }
    for (const auto& [prio, v] : by_priority(ax)) {
        const int x = int(std::lround(px(v)));
        const std::string label = PlotTickLabel(v);
        const int x0 = x - PlotTextWidth(label, kScale) / 2, x1 = x0 + PlotTextWidth(label, kScale);
        if (!free_span(x0, x1)) continue;
        placed.emplace_back(x0, x1);
        c.Text(x0, area.y1 + 10, label, kScale, black);
    }
    placed.clear();
    for (double v : ay.major) {
        const int y = int(std::lround(py(v)));
        c.Line(area.x0, y, area.x1, y, grid, 0);
        c.Line(area.x0 - 5, y, area.x0, y, frame, 0);
    }
    for (const auto& [prio, v] : by_priority(ay)) {
        const int y = int(std::lround(py(v)));
        const std::string label = PlotTickLabel(v);
        const int y0 = y - kCharH / 2;
        if (!free_span(y0 - 2, y0 + kCharH + 2)) continue;
        placed.emplace_back(y0 - 2, y0 + kCharH + 2);
        c.Text(area.x0 - 8 - PlotTextWidth(label, kScale), y0, label, kScale, black);
    }
    for (double v : ax.minor) {
        const int x = int(std::lround(px(v)));
        c.Line(x, area.y1, x, area.y1 + 3, frame, 0);
    }
    for (double v : ay.minor) {
        const int y = int(std::lround(py(v)));
        c.Line(area.x0 - 3, y, area.x0, y, frame, 0);
    }
    c.Line(area.x0, area.y0, area.x1, area.y0, frame, 0);
    c.Line(area.x0, area.y1, area.x1, area.y1, frame, 0);
    c.Line(area.x0, area.y0, area.x0, area.y1, frame, 0);
    c.Line(area.x1, area.y0, area.x1, area.y1, frame, 0);

    // Labels and title.
    if (!spec.title.empty())
        c.Text((spec.width - PlotTextWidth(spec.title, kScale)) / 2, 16, spec.title, kScale, black);
    if (!spec.x_label.empty())
        c.Text((area.x0 + area.x1 - PlotTextWidth(spec.x_label, kScale)) / 2,
               spec.height - 10 - kCharH, spec.x_label, kScale, black);
    if (!spec.y_label.empty())
        c.Text(12, (area.y0 + area.y1 + PlotTextWidth(spec.y_label, kScale)) / 2, spec.y_label,
               kScale, black, true);

    // Series, clipped to the plot area.
    c.SetClip({area.x0 + 1, area.y0 + 1, area.x1 - 1, area.y1 - 1});
    std::vector<std::vector<std::pair<double, double>>> drawn;  // pixel positions per series
    std::vector<bool> connected;
    for (const PlotSeries& s : spec.series) {
        std::vector<std::pair<double, double>>& pts = drawn.emplace_back();
        connected.push_back(s.connect);
        for (const PlotPoint& p : s.points)
            if (Usable(p.x, spec.log_x) && Usable(p.y, spec.log_y))
                pts.emplace_back(px(p.x), py(p.y));
        if (s.connect)
            for (std::size_t i = 1; i < pts.size(); ++i)
                c.Line(pts[i - 1].first, pts[i - 1].second, pts[i].first, pts[i].second, s.color,
                       1);
        for (const auto& [x, y] : pts)
            c.Marker(int(std::lround(x)), int(std::lround(y)), s.marker, s.color);
    }

    // Legend in a corner of the plot area.
    if (!spec.legend.empty()) {
        constexpr int kRow = kCharH + 8, kSample = 30, kPad = 8;
        int text_w = 0;
        for (const PlotLegendEntry& e : spec.legend)
            text_w = std::max(text_w, PlotTextWidth(e.label, kScale));
        const int w = kPad + kSample + 8 + text_w + kPad;
        const int h = kPad + int(spec.legend.size()) * kRow - 8 + kPad;
        // The corner whose box covers the fewest drawn points (top right on ties).
        const int corners[4][2] = {{area.x1 - 10 - w, area.y0 + 10},
                                   {area.x0 + 10, area.y0 + 10},
                                   {area.x1 - 10 - w, area.y1 - 10 - h},
                                   {area.x0 + 10, area.y1 - 10 - h}};
        int best = 0;
        std::size_t best_covered = std::numeric_limits<std::size_t>::max();
        for (int k = 0; k < 4; ++k) {
            const int bx = corners[k][0], by = corners[k][1];
            auto inside = [&](double x, double y) {
                return x >= bx - 6 && x <= bx + w + 6 && y >= by - 6 && y <= by + h + 6;
            };
            std::size_t covered = 0;
            for (std::size_t d = 0; d < drawn.size(); ++d) {
                const auto& pts = drawn[d];
                for (std::size_t i = 0; i < pts.size(); ++i) {
                    covered += 4 * inside(pts[i].first, pts[i].second);  // markers count more
                    if (i == 0 || !connected[d]) continue;
                    for (int t = 1; t < 8; ++t) {  // samples of the connecting segment
                        const double f = t / 8.0;
                        covered +=
                            inside(pts[i - 1].first + f * (pts[i].first - pts[i - 1].first),
                                   pts[i - 1].second + f * (pts[i].second - pts[i - 1].second));
                    }
                }
            }
            if (covered < best_covered) best_covered = covered, best = k;
        }
        const int x0 = corners[best][0], y0 = corners[best][1];
        c.FillRect(x0, y0, x0 + w, y0 + h, {255, 255, 255});
        c.Line(x0, y0, x0 + w, y0, frame, 0);
        c.Line(x0, y0 + h, x0 + w, y0 + h, frame, 0);
        c.Line(x0, y0, x0, y0 + h, frame, 0);
        c.Line(x0 + w, y0, x0 + w, y0 + h, frame, 0);
        for (std::size_t i = 0; i < spec.legend.size(); ++i) {
            const PlotLegendEntry& e = spec.legend[i];
            const int ty = y0 + kPad + int(i) * kRow;
            const int cy = ty + kCharH / 2;
            if (e.line) c.Line(x0 + kPad, cy, x0 + kPad + kSample, cy, e.color, 1);
            c.Marker(x0 + kPad + kSample / 2, cy, e.marker, e.color);
            c.Text(x0 + kPad + kSample + 8, ty, e.label, kScale, black);
        }
    }
    return c.ToImage();
}

void WritePlotPng(const std::string& path, const PlotSpec& spec) {
    WritePngPreview(path, RenderPlot(spec), 0.0);
}

}  // namespace wavelux::tools
