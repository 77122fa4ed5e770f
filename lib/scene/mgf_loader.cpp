// MGF (Materials and Geometry Format, G. Ward, 1995) scene loading.
//
// Supported: v/p/n vertex contexts (with `=` and `= template` forms), f faces (any vertex
// count, holes given by seams), c/cxy/cspec/cct/cmix colour contexts, m/rd/rs/td/ts/ed/sides/ir
// material contexts, hierarchical o objects, xf transforms (-t -rx -ry -rz -s -mx -my -mz -i -a),
// i includes with an optional transform, and the primitives sph, cyl, cone, ring, torus and
// prism, tessellated at MgfOptions::sphere_segments. Unsupported: ies (warned), transmission
// (td/ts, warned once), vertex normals (faces are flat) and the index of refraction (ignored).
//
// Colour: MGF colours are CIE 1931 (x, y) chromaticities or spectra. They are converted to
// linear RGB with the Rec. 709 / sRGB primaries but the equal-energy white point E
// (x = y = 1/3) instead of D65: MGF's neutral is equal-energy white ("c" alone is neutral
// grey, x = y = 1/3), so E maps it to neutral RGB (1, 1, 1) with no chromatic adaptation.
// Every colour is scaled to luminance Y = 1, so "rd 0.5" with any colour gives a diffuse
// reflectance whose luminance is 0.5 (for in-gamut colours).
//
// Units: `ed` is diffuse emittance in lm/m²; a Lambertian emitter of exitance M has luminance
// M/π cd/m². wavelux emission is radiance in W/(sr·m²), so the luminance is divided by
// 179 lm/W, the luminous efficacy Radiance uses for equal-energy white:
//     emission = colour × ed / (π × 179).
// Lengths are metres.

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <set>
#include <string_view>
#include <unordered_map>

#include "scene/loader.h"

namespace wavelux {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
constexpr double kLuminousEfficacy = 179.0;  // lm/W (Radiance's white-light efficacy)
constexpr float kMaxReflectance = 0.999f;    // the material model needs ρ < 1

// ---------------------------------------------------------------------------------------
// Colour

using Mat3 = std::array<std::array<double, 3>, 3>;

Vec3 Mul(const Mat3& m, const Vec3& v) {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

Mat3 Inverse(const Mat3& m) {
    const double a = m[0][0], b = m[0][1], c = m[0][2];
    const double d = m[1][0], e = m[1][1], f = m[1][2];
    const double g = m[2][0], h = m[2][1], i = m[2][2];
    const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    Mat3 r;
    r[0] = {(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det};
    r[1] = {(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det};
    r[2] = {(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det};
    return r;
}

// XYZ → linear RGB for the Rec. 709 primaries with the equal-energy white point (see top).
const Mat3& XyzToRgb() {
    static const Mat3 m = [] {
        const double xy[3][2] = {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}};
        Mat3 p;  // columns: XYZ of each primary with Y = 1
        for (int k = 0; k < 3; ++k) {
            p[0][k] = xy[k][0] / xy[k][1];
            p[1][k] = 1.0;
            p[2][k] = (1.0 - xy[k][0] - xy[k][1]) / xy[k][1];
        }
        // Scale the primaries so RGB (1, 1, 1) is the white point E, XYZ (1, 1, 1).
        const Vec3 s = Mul(Inverse(p), Vec3{1, 1, 1});
        for (int r = 0; r < 3; ++r) {
            p[r][0] *= s.x;
            p[r][1] *= s.y;
            p[r][2] *= s.z;
        }
        return Inverse(p);
    }();
    return m;
}

// Piecewise-Gaussian fit of the CIE 1931 2° colour matching functions (Wyman, Sloan and
// Shirley 2013); accurate to well under the precision of MGF spectra.
double Lobe(double l, double mu, double s1, double s2) {
    const double t = (l - mu) / (l < mu ? s1 : s2);
    return std::exp(-0.5 * t * t);
}
Vec3 Cmf(double l) {
    const double x = 1.056 * Lobe(l, 599.8, 37.9, 31.0) + 0.362 * Lobe(l, 442.0, 16.0, 26.7) -
                     0.065 * Lobe(l, 501.1, 20.4, 26.2);
    const double y = 0.821 * Lobe(l, 568.8, 46.9, 40.5) + 0.286 * Lobe(l, 530.9, 16.3, 31.1);
    const double z = 1.217 * Lobe(l, 437.0, 11.8, 36.0) + 0.681 * Lobe(l, 459.0, 26.0, 13.8);
    return {x, y, z};
}

// XYZ of a spectrum given as a function of wavelength (nm), integrated over 380–780 nm.
template <typename F>
Vec3 SpectrumXyz(F&& spectrum) {
    Vec3 xyz{};
    for (double l = 380; l <= 780; l += 1) xyz += Cmf(l) * spectrum(l);
    return xyz;
}

// A colour: CIE XYZ normalized to Y = 1.
struct Color {
    Vec3 xyz{1, 1, 1};  // equal-energy neutral
};

Rgb ToRgb(const Color& c) {
    const Vec3 v = Mul(XyzToRgb(), c.xyz);
    return {float(v.x), float(v.y), float(v.z)};
}

// ---------------------------------------------------------------------------------------
// Transforms: similarity transforms p → s R p + t (R orthogonal, possibly a reflection).

struct Xform {
    Mat3 m{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};  // s R
    Vec3 t{};
    double det = 1;  // sign tells whether the transform mirrors

    Vec3 Point(const Vec3& p) const { return Mul(m, p) + t; }
    Vec3 Dir(const Vec3& d) const { return Mul(m, d); }
};

// `b` applied after `a`.
Xform Then(const Xform& a, const Xform& b) {
    Xform r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            r.m[i][j] = b.m[i][0] * a.m[0][j] + b.m[i][1] * a.m[1][j] + b.m[i][2] * a.m[2][j];
    r.t = b.Point(a.t);
    r.det = a.det * b.det;
    return r;
}

Xform Rotation(int axis, double degrees) {
    const double a = degrees * kPi / 180.0, c = std::cos(a), s = std::sin(a);
    Xform x;
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    x.m[i][i] = c;
    x.m[i][j] = -s;
    x.m[j][i] = s;
    x.m[j][j] = c;
    return x;
}

// ---------------------------------------------------------------------------------------
// Contexts

struct Vertex {
    Vec3 p{};
    Vec3 n{};
    bool has_normal = false;
};

struct MgfMaterial {
    double rd = 0, rs = 0, alpha = 0, td = 0, ts = 0, ed = 0;
    Color rd_color, rs_color, ed_color;
    int sides = 2;
    SourceLocation origin;  // where it was defined
    // Bookkeeping: the wavelux material made from the current values (-1 when stale).
    std::int64_t index = -1;
    int version = 0;
};

struct Line {
    std::vector<std::string_view> tokens;  // views into the reader's buffer
    int number = 0;
};

// Maps keyed by name that can be searched with a string_view (no allocation per lookup).
struct NameHash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept {
        return std::hash<std::string_view>{}(s);
    }
};
template <typename T>
using NameMap = std::unordered_map<std::string, T, NameHash, std::equal_to<>>;

template <typename T>
T& Slot(NameMap<T>& map, std::string_view key) {
    auto it = map.find(key);
    if (it == map.end()) it = map.emplace(std::string(key), T{}).first;
    return it->second;
}

// Reads a file line by line through a block buffer; the returned lines (without the '\n')
// stay valid until the next call.
class LineReader {
  public:
    explicit LineReader(const fs::path& path) : file_(std::fopen(path.c_str(), "rb")) {}
    ~LineReader() {
        if (file_) std::fclose(file_);
    }
    LineReader(const LineReader&) = delete;
    LineReader& operator=(const LineReader&) = delete;
    bool ok() const { return file_ != nullptr; }

    bool Next(std::string_view& line) {
        for (;;) {
            const char* b = buf_.data() + pos_;
            if (const void* nl = std::memchr(b, '\n', end_ - pos_)) {
                const std::size_t len = std::size_t(static_cast<const char*>(nl) - b);
                line = {b, len};
                pos_ += len + 1;
                return true;
            }
            if (eof_) {
                if (pos_ == end_) return false;
                line = {b, end_ - pos_};  // last line without a newline
                pos_ = end_;
                return true;
            }
            // Keep the partial line, then fill the rest of the buffer (grown for long lines).
            std::memmove(buf_.data(), b, end_ - pos_);
            end_ -= pos_;
            pos_ = 0;
            if (buf_.size() - end_ < kBlock / 2) buf_.resize(std::max(buf_.size() * 2, kBlock));
            const std::size_t got = std::fread(buf_.data() + end_, 1, buf_.size() - end_, file_);
            end_ += got;
            if (got == 0) eof_ = true;
        }
    }

  private:
    static constexpr std::size_t kBlock = std::size_t(1) << 16;
    std::FILE* file_;
    std::string buf_;
    std::size_t pos_ = 0, end_ = 0;
    bool eof_ = false;
};

// Splits `s` at white space (as istream >> does) into views appended to `out`.
void Split(std::string_view s, std::vector<std::string_view>& out) {
    auto space = [](char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
    };
    std::size_t i = 0;
    const std::size_t n = s.size();
    while (i < n) {
        while (i < n && space(s[i])) ++i;
        const std::size_t start = i;
        while (i < n && !space(s[i])) ++i;
        if (i > start) out.push_back(s.substr(start, i - start));
    }
}

// Surfaces a file's entities will add, estimated from the first token of every line (a quick
// pre-scan used to reserve memory): a face with k ≤ 4 vertices gives one, a larger one k − 2
// triangles, a primitive its tessellation's count, an include (up to `depth` levels) its
// file's estimate times the instances of its -a/-i arrays. Arrays in xf contexts are not
// expanded, so this is a lower bound for most files.
std::size_t EstimateSurfaces(const fs::path& path, int segments, int depth) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return 0;
    const auto n = std::size_t(segments), half = std::size_t(std::max(3, segments / 2));
    auto primitive = [&](std::string_view e) -> std::size_t {
        if (e == "sph" || e == "torus") return n * half;
        if (e == "cyl" || e == "cone" || e == "ring") return n;
        if (e == "prism") return 6;
        return 0;
    };
    std::vector<char> buf(std::size_t(1) << 16);
    enum { kStart, kToken, kRest } state = kStart;
    enum { kOther, kFace, kInclude } kind = kOther;
    char token[8];
    std::size_t len = 0, total = 0, got = 0, words = 0;
    bool in_word = false;
    std::string include;  // the rest of an "i" line
    auto end_line = [&]() {
        if (state == kToken) total += primitive({token, len});
        if (kind == kFace) total += words <= 4 ? 1 : words - 2;
        if (kind == kInclude && depth > 0) {
            std::vector<std::string_view> t;
            Split(include, t);
            double instances = 1;
            for (std::size_t k = 1; k + 1 < t.size(); ++k)
                if (t[k] == "-a" || t[k] == "-i")
                    instances *= std::max(1.0, std::strtod(std::string(t[k + 1]).c_str(), nullptr));
            const fs::path inc(t.empty() ? std::string_view() : t[0]);
            if (!t.empty() && inc.is_relative() && instances <= 1e6)
                total += std::size_t(instances) *
                         EstimateSurfaces(path.parent_path() / inc, segments, depth - 1);
        }
        state = kStart;
        kind = kOther;
    };
    while ((got = std::fread(buf.data(), 1, buf.size(), f)) > 0) {
        for (std::size_t i = 0; i < got; ++i) {
            if (state == kRest && kind == kOther) {  // nothing more to see on this line
                const void* nl = std::memchr(buf.data() + i, '\n', got - i);
                if (!nl) break;
                i = std::size_t(static_cast<const char*>(nl) - buf.data());
            }
            const char c = buf[i];
            if (c == '\n') {
                end_line();
                continue;
            }
            const bool space = c == ' ' || c == '\t' || c == '\r';
            if (state == kStart) {
                if (space) continue;
                state = kToken;
                len = 0;
            }
            if (state == kToken) {
                if (!space) {
                    if (len < sizeof token)
                        token[len++] = c;
                    else
                        state = kRest;  // longer than any entity counted here
                    continue;
                }
                kind = len == 1 && token[0] == 'f'   ? kFace
                       : len == 1 && token[0] == 'i' ? kInclude
                                                     : kOther;
                if (kind == kOther) total += primitive({token, len});
                state = kRest;
                words = 0;
                in_word = false;
                include.clear();
            }
            if (kind == kFace) {  // count the vertex names
                if (!space && !in_word) ++words;
                in_word = !space;
            } else if (kind == kInclude) {
                include += c;
            }
        }
    }
    end_line();
    std::fclose(f);
    return total;
}

class MgfLoader {
  public:
    MgfLoader(Scene& scene, const MgfOptions& options) : scene_(scene), options_(options) {
        if (options_.sphere_segments < 3)
            throw SettingsError(fmt::format("MGF sphere_segments must be at least 3 (got {})",
                                            options_.sphere_segments));
        xforms_.push_back({Xform{}});
        unnamed_material_ = std::make_unique<MgfMaterial>();
        material_ = unnamed_material_.get();
        color_ = &unnamed_color_;
        vertex_ = &unnamed_vertex_;
    }

    void LoadFile(const fs::path& path, const SourceLocation& from) {
        std::error_code ec;
        const fs::path canonical = fs::weakly_canonical(path, ec);
        for (const fs::path& open : include_stack_) {
            if (open == canonical) {
                throw SceneError(from,
                                 fmt::format("include cycle: '{}' includes itself", path.string()));
            }
        }
        LineReader in(path);
        if (!in.ok()) {
            if (from.file.empty()) throw SceneError({path.string(), 0, {}}, "cannot open file");
            throw SceneError(from,
                             fmt::format("included file '{}' cannot be opened", path.string()));
        }
        include_stack_.push_back(canonical);
        const std::string file = path.string();
        const std::string stem = path.stem().string();
        const std::size_t xf_depth = xforms_.size(), o_depth = objects_.size();
        ++name_version_;  // the surface name depends on the file
        // Room for the faces and, as MGF materials are two-sided by default, their back copies:
        // the surface list is allocated once instead of growing (untouched capacity costs
        // address space, not memory).
        // The first file's estimate includes its included files.
        if (include_stack_.size() == 1) {
            const std::size_t estimate = EstimateSurfaces(path, Segments(), 16);
            scene_.ReserveSurfaces(2 * (estimate + estimate / 16));
        }
        int unknown = 0;
        std::string unknown_names;

        SourceLocation at{file, 0, {}};  // one per file; only the line changes
        Line line;
        std::string joined;  // a line continued with '\\'
        bool continued = false;
        int number = 0, start = 0;
        auto handle = [&](std::string_view text) {
            line.tokens.clear();
            Split(text, line.tokens);
            if (line.tokens.empty() || line.tokens[0][0] == '#') return;
            line.number = at.line = start;
            if (!Entity(line, at, path, stem, xf_depth, o_depth)) {
                ++unknown;
                if (unknown <= 5) {
                    unknown_names += unknown > 1 ? ", " : "";
                    unknown_names += line.tokens[0];
                }
            }
        };
        std::string_view raw;
        while (in.Next(raw)) {
            ++number;
            if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
            if (!continued) start = number;
            if (!raw.empty() && raw.back() == '\\') {  // continued on the next line
                if (!continued) joined.clear();
                joined.append(raw.data(), raw.size() - 1);
                joined += ' ';
                continued = true;
                continue;
            }
            if (continued) {
                joined += raw;
                continued = false;
                handle(joined);
            } else {
                handle(raw);
            }
        }
        if (continued) handle(joined);
        if (unknown > 0 && warned_.insert(file).second) {  // once per file, not per include
            scene_.warnings.push_back(
                fmt::format("{}: skipped {} line(s) with unknown MGF entities ({}{})", file,
                            unknown, unknown_names, unknown > 5 ? ", ..." : ""));
        }
        if (xforms_.size() != xf_depth || objects_.size() != o_depth) {
            if (warned_.insert(file + "#unbalanced").second)
                scene_.warnings.push_back(
                    fmt::format("{}: unbalanced xf or o contexts at the end of the file", file));
            xforms_.resize(xf_depth);
            objects_.resize(o_depth);
            ++name_version_;
        }
        include_stack_.pop_back();
    }

    void Finish() {
        if (transmission_materials_ > 0) {
            scene_.warnings.push_back(
                fmt::format("{}: transmission (td/ts) is not modelled; ignored in {} material(s)",
                            root_, transmission_materials_));
        }
        if (!clamped_.empty()) {
            scene_.warnings.push_back(fmt::format(
                "{}: {} material(s) had reflectances outside [0, 1) (rd + rs ≥ 1 or out-of-gamut "
                "colour) and were clamped: {}",
                root_, clamped_count_, clamped_));
        }
    }

    std::string root_;

  private:
    static double Number(std::string_view tok, const SourceLocation& at) {
        const char* b = tok.data();
        const char* end = b + tok.size();
        if (b != end && *b == '+' && b + 1 != end && b[1] != '-') ++b;  // strtod allows '+'
        double v = 0;
        const auto [p, ec] = std::from_chars(b, end, v);
        if (ec != std::errc{} || p != end) return SlowNumber(tok, at);
        if (!std::isfinite(v)) throw SceneError(at, fmt::format("non-finite number '{}'", tok));
        return v;
    }
    // strtod for what from_chars rejects (hexadecimal floats, out-of-range values, errors).
    static double SlowNumber(std::string_view tok, const SourceLocation& at) {
        const std::string s(tok);
        const char* b = s.c_str();
        char* e = nullptr;
        const double v = std::strtod(b, &e);
        if (e == b || *e != '\0') throw SceneError(at, fmt::format("malformed number '{}'", tok));
        if (!std::isfinite(v)) throw SceneError(at, fmt::format("non-finite number '{}'", tok));
        return v;
    }

    static void Args(const Line& l, const SourceLocation& at, std::size_t lo, std::size_t hi) {
        const std::size_t n = l.tokens.size() - 1;
        if (n >= lo && n <= hi) return;
        std::string want = lo == hi                ? fmt::format("{}", lo)
                           : hi == std::size_t(-1) ? fmt::format("at least {}", lo)
                                                   : fmt::format("{} to {}", lo, hi);
        throw SceneError(at,
                         fmt::format("'{}' takes {} argument(s), got {}", l.tokens[0], want, n));
    }

    // Handles one entity; false when it is unknown.
    bool Entity(const Line& l, const SourceLocation& at, const fs::path& path,
                const std::string& stem, std::size_t xf_depth, std::size_t o_depth) {
        const std::string_view e = l.tokens[0];
        const auto& t = l.tokens;
        auto num = [&](std::size_t i) { return Number(t[i], at); };
        // The commonest entities (v, p, f) come first.
        if (e == "v") {
            Context(l, at, vertices_, unnamed_vertex_, vertex_, "vertex");
        } else if (e == "f") {
            Args(l, at, 3, std::size_t(-1));
            face_.clear();
            for (std::size_t i = 1; i < t.size(); ++i) face_.push_back(Find(t[i], at).p);
            EmitOne(face_, at, stem);
        } else if (e == "p" || e == "n") {
            Args(l, at, 3, 3);
            const Vec3 v{num(1), num(2), num(3)};
            if (e == "p") {
                vertex_->p = v;
            } else {
                vertex_->n = v;
                vertex_->has_normal = Length(v) > 0;
            }
        } else if (e == "c") {
            Context(l, at, colors_, unnamed_color_, color_, "colour");
        } else if (e == "cxy") {
            Args(l, at, 2, 2);
            const double x = num(1), y = num(2);
            if (x >= 0 && y > 0 && x + y <= 1) {
                color_->xyz = {x / y, 1.0, (1 - x - y) / y};
            } else {  // real files contain e.g. "cxy 0 0": keep going with neutral grey
                if (warned_.insert(at.ToString()).second)
                    scene_.warnings.push_back(
                        fmt::format("{}: invalid chromaticity ({}, {}); using neutral grey",
                                    at.ToString(), x, y));
                color_->xyz = {1, 1, 1};
            }
        } else if (e == "cspec") {
            Args(l, at, 4, std::size_t(-1));
            const double lo = num(1), hi = num(2);
            std::vector<double> v;
            for (std::size_t i = 3; i < t.size(); ++i) v.push_back(num(i));
            if (!(hi > lo)) throw SceneError(at, "cspec needs l_max > l_min");
            const double step = (hi - lo) / double(v.size() - 1);
            SetSpectrum(at, SpectrumXyz([&](double lambda) {
                            if (lambda < lo || lambda > hi) return 0.0;
                            const double f = (lambda - lo) / step;
                            const std::size_t i = std::min(std::size_t(f), v.size() - 2);
                            const double w = f - double(i);
                            return v[i] * (1 - w) + v[i + 1] * w;
                        }));
        } else if (e == "cct") {
            Args(l, at, 1, 1);
            const double temp = num(1);
            if (!(temp > 0)) throw SceneError(at, "cct needs a positive temperature");
            SetSpectrum(at, SpectrumXyz([&](double lambda) {
                            const double lm = lambda * 1e-9;
                            return 1e-30 / (std::pow(lm, 5) * std::expm1(1.4388e-2 / (lm * temp)));
                        }));
        } else if (e == "cmix") {
            if (t.size() < 3 || t.size() % 2 == 0)
                throw SceneError(at, fmt::format("'cmix' takes weight/colour pairs, got {} "
                                                 "argument(s)",
                                                 t.size() - 1));
            Vec3 sum{};
            for (std::size_t i = 1; i + 1 < t.size(); i += 2) {
                const auto it = colors_.find(t[i + 1]);
                if (it == colors_.end())
                    throw SceneError(at, fmt::format("undefined colour '{}'", t[i + 1]));
                sum += it->second.xyz * num(i);
            }
            SetSpectrum(at, sum);
        } else if (e == "m") {
            MaterialContext(l, at);
        } else if (e == "rd" || e == "td" || e == "ed") {
            Args(l, at, 1, 1);
            const double v = num(1);
            if (v < 0) throw SceneError(at, fmt::format("'{}' must be non-negative", e));
            Touch();
            if (e == "rd") {
                material_->rd = v;
                material_->rd_color = *color_;
            } else if (e == "td") {
                material_->td = v;
            } else {
                material_->ed = v;
                material_->ed_color = *color_;
            }
        } else if (e == "rs" || e == "ts") {
            Args(l, at, 2, 2);
            const double v = num(1), a = num(2);
            if (v < 0 || a < 0)
                throw SceneError(at, fmt::format("'{}' values must be non-negative", e));
            Touch();
            if (e == "rs") {
                material_->rs = v;
                material_->alpha = a;
                material_->rs_color = *color_;
            } else {
                material_->ts = v;
            }
        } else if (e == "sides") {
            Args(l, at, 1, 1);
            if (t[1] != "1" && t[1] != "2") throw SceneError(at, "'sides' must be 1 or 2");
            Touch();
            material_->sides = t[1] == "1" ? 1 : 2;
        } else if (e == "ir") {
            Args(l, at, 2, 2);
            num(1), num(2);  // validated; refraction is not modelled
        } else if (e == "o") {
            if (t.size() == 1) {
                if (objects_.size() <= o_depth)
                    scene_.warnings.push_back(at.ToString() + ": 'o' end without a begin");
                else
                    objects_.pop_back();
                ++name_version_;
            } else {
                Args(l, at, 1, 1);
                objects_.emplace_back(t[1]);
                ++name_version_;
            }
        } else if (e == "xf") {
            if (t.size() == 1) {
                if (xforms_.size() <= xf_depth)
                    scene_.warnings.push_back(at.ToString() + ": 'xf' end without a begin");
                else
                    xforms_.pop_back();
            } else {
                PushXform(t, 1, at);
            }
        } else if (e == "i") {
            Args(l, at, 1, std::size_t(-1));
            fs::path inc(t[1]);
            if (inc.is_absolute())
                throw SceneError(at, fmt::format("include path '{}' must be relative", t[1]));
            inc = path.parent_path() / inc;
            if (!fs::exists(inc))
                throw SceneError(at,
                                 fmt::format("included file '{}' does not exist", inc.string()));
            const bool has_xf = t.size() > 2;
            if (has_xf) PushXform(t, 2, at);
            LoadFile(inc, at);
            if (has_xf) xforms_.pop_back();
            ++name_version_;  // back in this file
        } else if (e == "ies") {
            if (warned_.insert(at.ToString()).second)
                scene_.warnings.push_back(fmt::format(
                    "{}: 'ies' luminaires are unsupported in MGF files; skipped", at.ToString()));
        } else if (e == "sph") {
            Args(l, at, 2, 2);
            Sphere(Find(t[1], at).p, num(2), at, stem);
        } else if (e == "cyl") {
            Args(l, at, 3, 3);
            const double r = num(2);
            Cone(Find(t[1], at).p, r, Find(t[3], at).p, r, at, stem);
        } else if (e == "cone") {
            Args(l, at, 4, 4);
            Cone(Find(t[1], at).p, num(2), Find(t[3], at).p, num(4), at, stem);
        } else if (e == "ring") {
            Args(l, at, 3, 3);
            Ring(Find(t[1], at), num(2), num(3), at, stem);
        } else if (e == "torus") {
            Args(l, at, 3, 3);
            Torus(Find(t[1], at), num(2), num(3), at, stem);
        } else if (e == "prism") {
            Args(l, at, 4, std::size_t(-1));
            std::vector<Vec3> pts;
            for (std::size_t i = 1; i + 1 < t.size(); ++i) pts.push_back(Find(t[i], at).p);
            Prism(pts, num(t.size() - 1), at, stem);
        } else {
            return false;
        }
        return true;
    }

    // v/c contexts: "v", "v id", "v id =", "v id = template".
    template <typename T>
    void Context(const Line& l, const SourceLocation& at, NameMap<T>& map, T& unnamed, T*& current,
                 const char* kind) {
        const auto& t = l.tokens;
        Args(l, at, 0, 3);
        if (t.size() == 1) {
            unnamed = T{};
            current = &unnamed;
            return;
        }
        if (t.size() == 2) {
            const auto it = map.find(t[1]);
            if (it == map.end()) throw SceneError(at, fmt::format("undefined {} '{}'", kind, t[1]));
            current = &it->second;
            return;
        }
        if (t[2] != "=") throw SceneError(at, fmt::format("expected '=' after '{}'", t[1]));
        T value{};
        if (t.size() == 4) {
            const auto it = map.find(t[3]);
            if (it == map.end()) throw SceneError(at, fmt::format("undefined {} '{}'", kind, t[3]));
            value = it->second;
        }
        T& slot = Slot(map, t[1]);
        slot = value;
        current = &slot;
    }

    void MaterialContext(const Line& l, const SourceLocation& at) {
        const auto& t = l.tokens;
        Args(l, at, 0, 3);
        if (t.size() == 1) {
            unnamed_material_ = std::make_unique<MgfMaterial>();
            material_ = unnamed_material_.get();
            material_->origin = at;
            material_name_.clear();
            return;
        }
        if (t.size() == 2) {
            const auto it = materials_.find(t[1]);
            if (it == materials_.end())
                throw SceneError(at, fmt::format("undefined material '{}'", t[1]));
            material_ = &it->second;
            material_name_ = std::string(t[1]);
            return;
        }
        if (t[2] != "=") throw SceneError(at, fmt::format("expected '=' after '{}'", t[1]));
        MgfMaterial value;
        if (t.size() == 4) {
            const auto it = materials_.find(t[3]);
            if (it == materials_.end())
                throw SceneError(at, fmt::format("undefined material '{}'", t[3]));
            value = it->second;
        }
        MgfMaterial& slot = Slot(materials_, t[1]);
        const int version = slot.version;
        slot = value;
        slot.index = -1;  // a (re)definition is a new wavelux material
        slot.version = version + 1;
        material_ = &slot;
        material_name_ = std::string(t[1]);
        slot.origin = at;
    }

    void Touch() {
        if (material_->index >= 0) {
            material_->index = -1;
            material_->version++;
        }
    }

    void SetSpectrum(const SourceLocation& at, const Vec3& xyz) {
        if (!(xyz.y > 0)) throw SceneError(at, "colour has zero or negative luminance");
        color_->xyz = xyz / xyz.y;
    }

    const Vertex& Find(std::string_view name, const SourceLocation& at) const {
        const auto it = vertices_.find(name);
        if (it == vertices_.end()) throw SceneError(at, fmt::format("undefined vertex '{}'", name));
        return it->second;
    }

    // The wavelux material for the current MGF material, created on first use.
    std::uint32_t CurrentMaterial(const SourceLocation& at) {
        MgfMaterial& mm = *material_;
        if (mm.index >= 0) return std::uint32_t(mm.index);
        std::string base = material_name_.empty() ? "mgf.unnamed" : material_name_;
        std::string name = base;
        for (int k = 2; scene_.FindMaterial(name) >= 0; ++k) name = fmt::format("{}~{}", base, k);
        Material m;
        m.name = name;
        m.origin = mm.origin.file.empty() ? at : mm.origin;
        m.two_sided = mm.sides == 2;
        Rgb d = ToRgb(mm.rd_color) * float(mm.rd);
        Rgb s = ToRgb(mm.rs_color) * float(mm.rs);
        bool clamped = false;
        for (int i = 0; i < 3; ++i) {
            if (d[i] < 0) d[i] = 0, clamped = true;
            if (s[i] < 0) s[i] = 0, clamped = true;
            const float sum = d[i] + s[i];
            if (sum >= kMaxReflectance) {
                d[i] *= kMaxReflectance / sum;
                s[i] *= kMaxReflectance / sum;
                clamped = true;
            }
        }
        m.diffuse = d;
        if (mm.rs > 0 && s.Max() > 0) {
            WardLobe w;
            w.specular = s;
            // Ward's alpha must be positive; MGF's alpha = 0 (a mirror) becomes very sharp.
            w.alpha_x = w.alpha_y = float(std::max(mm.alpha, 0.005));
            m.ward = w;
        }
        Rgb emit = ToRgb(mm.ed_color) * float(mm.ed / (kPi * kLuminousEfficacy));
        for (int i = 0; i < 3; ++i) {
            if (emit[i] < 0) emit[i] = 0, clamped = true;
        }
        m.emission = emit;
        // Files often redefine a material with identical values; reuse the earlier one.
        std::vector<std::uint32_t>& made = made_[base];
        for (std::uint32_t k : made) {
            if (Same(scene_.materials[k], m)) {
                mm.index = k;
                return k;
            }
        }
        if (clamped) {
            ++clamped_count_;
            if (clamped_count_ <= 5) clamped_ += (clamped_count_ > 1 ? ", " : "") + name;
            if (clamped_count_ == 6) clamped_ += ", ...";
        }
        if (mm.td > 0 || mm.ts > 0) ++transmission_materials_;
        mm.index = scene_.AddMaterial(std::move(m));
        made.push_back(std::uint32_t(mm.index));
        return std::uint32_t(mm.index);
    }

    static bool Same(const Material& a, const Material& b) {
        if (!(a.diffuse == b.diffuse) || !(a.emission == b.emission) ||
            a.two_sided != b.two_sided || bool(a.ward) != bool(b.ward))
            return false;
        return !a.ward ||
               (a.ward->specular == b.ward->specular && a.ward->alpha_x == b.ward->alpha_x &&
                a.ward->alpha_y == b.ward->alpha_y);
    }

    // Parses transform arguments t[first..] into a list of instance transforms and pushes
    // their composition with the enclosing context.
    void PushXform(const std::vector<std::string_view>& t, std::size_t first,
                   const SourceLocation& at) {
        struct Block {
            Xform x;
            int count = 1;
            bool array = false;
        };
        std::vector<Block> blocks(1);
        auto need = [&](std::size_t i, std::size_t n) {
            if (i + n >= t.size())
                throw SceneError(at, fmt::format("transform flag '{}' needs {} value(s)", t[i], n));
        };
        for (std::size_t i = first; i < t.size(); ++i) {
            const std::string_view f = t[i];
            Xform a;
            if (f == "-t") {
                need(i, 3);
                a.t = {Number(t[i + 1], at), Number(t[i + 2], at), Number(t[i + 3], at)};
                i += 3;
            } else if (f == "-rx" || f == "-ry" || f == "-rz") {
                need(i, 1);
                a = Rotation(f[2] - 'x', Number(t[++i], at));
            } else if (f == "-s") {
                need(i, 1);
                const double s = Number(t[++i], at);
                if (s == 0) throw SceneError(at, "transform scale must be non-zero");
                for (int k = 0; k < 3; ++k) a.m[k][k] = s;
                a.det = s > 0 ? 1 : -1;
            } else if (f == "-mx" || f == "-my" || f == "-mz") {
                a.m[f[2] - 'x'][f[2] - 'x'] = -1;
                a.det = -1;
            } else if (f == "-i" || f == "-a") {
                need(i, 1);
                const double n = Number(t[++i], at);
                if (n < 1 || n != std::floor(n) || n > 100000)
                    throw SceneError(at, fmt::format("'{}' needs a positive integer", f));
                blocks.push_back({Xform{}, int(n), f == "-a"});
                continue;
            } else {
                throw SceneError(at, fmt::format("unknown transform flag '{}'", f));
            }
            blocks.back().x = Then(blocks.back().x, a);
        }
        std::vector<Xform> local{Xform{}};
        for (const Block& b : blocks) {
            std::vector<Xform> next;
            if (b.array) {
                for (const Xform& e : local) {
                    Xform x = e;
                    for (int k = 0; k < b.count; ++k) {
                        next.push_back(x);
                        x = Then(x, b.x);
                    }
                }
            } else {
                for (Xform x : local) {
                    for (int k = 0; k < b.count; ++k) x = Then(x, b.x);
                    next.push_back(x);
                }
            }
            local = std::move(next);
        }
        std::vector<Xform> combined;
        for (const Xform& outer : xforms_.back())
            for (const Xform& inner : local) combined.push_back(Then(inner, outer));
        if (combined.size() > 1000000) throw SceneError(at, "transform arrays are too large");
        xforms_.push_back(std::move(combined));
    }

    // "object.sub.part" from the enclosing `o` contexts, else the file's stem; cached until
    // the objects or the file change.
    const std::string& SurfaceName(const std::string& stem) {
        if (name_cached_ != name_version_ || (objects_.empty() && surface_name_ != stem)) {
            surface_name_.clear();
            for (const std::string& o : objects_) {
                if (!surface_name_.empty()) surface_name_ += '.';
                surface_name_ += o;
            }
            if (objects_.empty()) surface_name_ = stem;
            name_cached_ = name_version_;
        }
        return surface_name_;
    }

    // Adds polygons given in untransformed coordinates, once per instance transform.
    void Emit(const std::vector<std::vector<Vec3>>& polys, const SourceLocation& at,
              const std::string& stem) {
        const std::uint32_t mat = CurrentMaterial(at);
        const std::string& name = SurfaceName(stem);
        for (const Xform& x : xforms_.back())
            for (const auto& poly : polys) AddPlaced(poly, x, mat, name, at);
    }
    void EmitOne(const std::vector<Vec3>& poly, const SourceLocation& at, const std::string& stem) {
        const std::uint32_t mat = CurrentMaterial(at);
        const std::string& name = SurfaceName(stem);
        for (const Xform& x : xforms_.back()) AddPlaced(poly, x, mat, name, at);
    }

    void AddPlaced(const std::vector<Vec3>& poly, const Xform& x, std::uint32_t mat,
                   const std::string& name, const SourceLocation& at) {
        placed_.clear();
        for (const Vec3& p : poly) placed_.push_back(x.Point(p));
        // A mirroring transform reverses the winding; restore the orientation.
        if (x.det < 0) std::reverse(placed_.begin(), placed_.end());
        AddFace(placed_, mat, name, at);
    }

    void AddFace(const std::vector<Vec3>& v, std::uint32_t mat, const std::string& name,
                 const SourceLocation& at) {
        // Drop consecutive duplicates (including last == first).
        std::vector<Vec3>& u = unique_;
        u.clear();
        for (const Vec3& p : v)
            if (u.empty() || !(u.back() == p)) u.push_back(p);
        while (u.size() > 1 && u.front() == u.back()) u.pop_back();
        if (u.size() < 3) {
            scene_.warnings.push_back(
                fmt::format("{}: dropped degenerate face '{}'", at.ToString(), name));
            return;
        }
        // Keep room for every surface's back copy too (MGF materials are two-sided by default),
        // so neither growth nor Finalize copies the list; usually the estimate in LoadFile
        // already covers it.
        const std::size_t pieces = u.size() - 2, size = scene_.surfaces.size();
        if (2 * (size + pieces) > scene_.surfaces.capacity())
            scene_.ReserveSurfaces(size + 2 * pieces);
        bool repeated = false;
        for (std::size_t i = 0; i < u.size() && !repeated; ++i)
            for (std::size_t j = i + 1; j < u.size(); ++j)
                if (u[i] == u[j]) {
                    repeated = true;
                    break;
                }
        if (u.size() <= 4 && !repeated) {
            scene_.AddPolygon(u, mat, name, at);
            return;
        }
        for (const auto& tri : EarClip(u))
            scene_.AddPolygon({u[tri[0]], u[tri[1]], u[tri[2]]}, mat, name, at);
    }

    // Ear clipping of a polygon that may contain seams (edges traversed in both directions
    // joining a hole to the outline): vertices at the same position as an ear's corners do
    // not block it, which is what makes bridged holes triangulate correctly.
    static std::vector<std::array<std::size_t, 3>> EarClip(const std::vector<Vec3>& p) {
        Vec3 normal{};
        const std::size_t n = p.size();
        for (std::size_t i = 0; i < n; ++i) normal += Cross(p[i], p[(i + 1) % n]);
        // Project onto the plane of the dominant normal axis, keeping counter-clockwise order.
        int ax = 0;
        if (std::abs(normal.y) > std::abs(normal[ax])) ax = 1;
        if (std::abs(normal.z) > std::abs(normal[ax])) ax = 2;
        const int ix = (ax + 1) % 3, iy = (ax + 2) % 3;
        const double sign = normal[ax] >= 0 ? 1 : -1;
        std::vector<Vec2> q(n);
        for (std::size_t i = 0; i < n; ++i) q[i] = {p[i][ix], sign * p[i][iy]};
        auto cross = [&](std::size_t a, std::size_t b, std::size_t c) {
            return (q[b].x - q[a].x) * (q[c].y - q[a].y) - (q[b].y - q[a].y) * (q[c].x - q[a].x);
        };
        auto same = [&](std::size_t a, std::size_t b) {
            return q[a].x == q[b].x && q[a].y == q[b].y;
        };
        double scale = 0;
        for (std::size_t i = 0; i < n; ++i)
            scale = std::max({scale, std::abs(q[i].x - q[0].x), std::abs(q[i].y - q[0].y)});
        const double eps = 1e-12 * scale * scale;
        std::vector<std::size_t> idx(n);
        for (std::size_t i = 0; i < n; ++i) idx[i] = i;
        std::vector<std::array<std::size_t, 3>> tris;
        while (idx.size() > 3) {
            const std::size_t m = idx.size();
            std::size_t best = m;
            for (std::size_t i = 0; i < m && best == m; ++i) {
                const std::size_t a = idx[(i + m - 1) % m], b = idx[i], c = idx[(i + 1) % m];
                if (cross(a, b, c) <= eps) continue;
                bool ear = true;
                for (std::size_t k : idx) {
                    if (k == a || k == b || k == c || same(k, a) || same(k, b) || same(k, c))
                        continue;
                    if (cross(a, b, k) >= 0 && cross(b, c, k) >= 0 && cross(c, a, k) >= 0) {
                        ear = false;
                        break;
                    }
                }
                if (ear) best = i;
            }
            if (best == m) {
                // No ear: drop a degenerate (collinear) corner if there is one, else clip the
                // most convex corner so the loop always terminates.
                double top = -std::numeric_limits<double>::infinity();
                for (std::size_t i = 0; i < m; ++i) {
                    const double c = cross(idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
                    if (std::abs(c) <= eps) {
                        best = i;
                        break;
                    }
                    if (c > top) top = c, best = i;
                }
                const std::size_t a = idx[(best + m - 1) % m], b = idx[best],
                                  c = idx[(best + 1) % m];
                if (std::abs(cross(a, b, c)) > eps) tris.push_back({a, b, c});
            } else {
                tris.push_back({idx[(best + m - 1) % m], idx[best], idx[(best + 1) % m]});
            }
            idx.erase(idx.begin() + long(best));
        }
        if (std::abs(cross(idx[0], idx[1], idx[2])) > eps) tris.push_back({idx[0], idx[1], idx[2]});
        return tris;
    }

    // Orients every polygon so its normal points away from (outward) or toward a reference
    // point given per polygon.
    static void Orient(std::vector<Vec3>& poly, const Vec3& ref, bool outward) {
        Vec3 area{}, c{};
        for (std::size_t i = 0; i < poly.size(); ++i) {
            area += Cross(poly[i], poly[(i + 1) % poly.size()]);
            c += poly[i];
        }
        c = c / double(poly.size());
        if ((Dot(area, c - ref) > 0) != outward) std::reverse(poly.begin(), poly.end());
    }

    int Segments() const { return options_.sphere_segments; }

    static void Frame(const Vec3& axis, Vec3& u, Vec3& w) {
        Vec3 t, b;
        OrthonormalBasis(axis, t, b);
        u = t;
        w = Cross(axis, u);
    }

    void Sphere(const Vec3& c, double r, const SourceLocation& at, const std::string& stem) {
        if (r == 0) throw SceneError(at, "sphere radius must be non-zero");
        const double rad = std::abs(r);
        const int nlon = Segments(), nlat = std::max(2, Segments() / 2);
        auto point = [&](int i, int j) {
            if (j == 0) return c + Vec3{0, 0, rad};
            if (j == nlat) return c - Vec3{0, 0, rad};
            const double th = kPi * j / nlat, ph = 2 * kPi * (i % nlon) / nlon;
            return c +
                   Vec3{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)} *
                       rad;
        };
        std::vector<std::vector<Vec3>> polys;
        for (int j = 0; j < nlat; ++j) {
            for (int i = 0; i < nlon; ++i) {
                std::vector<Vec3> f;
                if (j == 0)
                    f = {point(i, 0), point(i, 1), point(i + 1, 1)};
                else if (j == nlat - 1)
                    f = {point(i, j), point(i, nlat), point(i + 1, j)};
                else
                    f = {point(i, j), point(i, j + 1), point(i + 1, j + 1), point(i + 1, j)};
                Orient(f, c, r > 0);
                polys.push_back(std::move(f));
            }
        }
        Emit(polys, at, stem);
    }

    void Cone(const Vec3& p1, double r1, const Vec3& p2, double r2, const SourceLocation& at,
              const std::string& stem) {
        if (r1 * r2 < 0) throw SceneError(at, "cone radii must have the same sign");
        if (r1 == 0 && r2 == 0) throw SceneError(at, "radius must be non-zero");
        const Vec3 axis = p2 - p1;
        if (!(Length(axis) > 0)) throw SceneError(at, "cylinder/cone end points coincide");
        const bool outward = r1 > 0 || r2 > 0;
        const double a1 = std::abs(r1), a2 = std::abs(r2);
        Vec3 u, w;
        Frame(Normalize(axis), u, w);
        const int n = Segments();
        auto ring = [&](const Vec3& c, double r, int i) {
            const double ph = 2 * kPi * (i % n) / n;
            return c + (u * std::cos(ph) + w * std::sin(ph)) * r;
        };
        std::vector<std::vector<Vec3>> polys;
        for (int i = 0; i < n; ++i) {
            std::vector<Vec3> f;
            if (a1 == 0)
                f = {p1, ring(p2, a2, i), ring(p2, a2, i + 1)};
            else if (a2 == 0)
                f = {ring(p1, a1, i), p2, ring(p1, a1, i + 1)};
            else
                f = {ring(p1, a1, i), ring(p2, a2, i), ring(p2, a2, i + 1), ring(p1, a1, i + 1)};
            // Reference: the axis point at the face's mean height.
            Vec3 m{};
            for (const Vec3& v : f) m += v;
            m = m / double(f.size());
            const Vec3 dir = Normalize(axis);
            Orient(f, p1 + dir * Dot(m - p1, dir), outward);
            polys.push_back(std::move(f));
        }
        Emit(polys, at, stem);
    }

    void Ring(const Vertex& c, double rmin, double rmax, const SourceLocation& at,
              const std::string& stem) {
        if (!c.has_normal) throw SceneError(at, "ring centre vertex needs a normal");
        if (rmin < 0 || !(rmax > rmin)) throw SceneError(at, "ring needs 0 ≤ rmin < rmax");
        const Vec3 nrm = Normalize(c.n);
        Vec3 u, w;
        Frame(nrm, u, w);
        const int n = Segments();
        auto pt = [&](double r, int i) {
            const double ph = 2 * kPi * (i % n) / n;
            return c.p + (u * std::cos(ph) + w * std::sin(ph)) * r;
        };
        std::vector<std::vector<Vec3>> polys;
        for (int i = 0; i < n; ++i) {
            if (rmin == 0)
                polys.push_back({c.p, pt(rmax, i), pt(rmax, i + 1)});
            else
                polys.push_back({pt(rmin, i), pt(rmax, i), pt(rmax, i + 1), pt(rmin, i + 1)});
        }
        Emit(polys, at, stem);  // counter-clockwise about the normal by construction
    }

    void Torus(const Vertex& c, double rmin, double rmax, const SourceLocation& at,
               const std::string& stem) {
        if (!c.has_normal) throw SceneError(at, "torus centre vertex needs a normal");
        if (rmin * rmax < 0 || (rmin != 0 && (rmin > 0) != (rmax > 0)) ||
            !(std::abs(rmax) > std::abs(rmin)))
            throw SceneError(at, "torus needs |rmin| < |rmax| with matching signs");
        const bool outward = rmax > 0;
        const double big = 0.5 * (std::abs(rmax) + std::abs(rmin));
        const double tube = 0.5 * (std::abs(rmax) - std::abs(rmin));
        const Vec3 nrm = Normalize(c.n);
        Vec3 u, w;
        Frame(nrm, u, w);
        const int n = Segments(), m = std::max(3, Segments() / 2);
        auto pt = [&](int i, int j) {
            const double ph = 2 * kPi * (i % n) / n, th = 2 * kPi * (j % m) / m;
            const Vec3 radial = u * std::cos(ph) + w * std::sin(ph);
            return c.p + radial * (big + tube * std::cos(th)) + nrm * (tube * std::sin(th));
        };
        std::vector<std::vector<Vec3>> polys;
        for (int i = 0; i < n; ++i) {
            for (int j = 0; j < m; ++j) {
                std::vector<Vec3> f = {pt(i, j), pt(i + 1, j), pt(i + 1, j + 1), pt(i, j + 1)};
                const double ph = 2 * kPi * (i + 0.5) / n;
                const Vec3 centre = c.p + (u * std::cos(ph) + w * std::sin(ph)) * big;
                Orient(f, centre, outward);
                polys.push_back(std::move(f));
            }
        }
        Emit(polys, at, stem);
    }

    void Prism(const std::vector<Vec3>& base, double length, const SourceLocation& at,
               const std::string& stem) {
        Vec3 area{};
        for (std::size_t i = 0; i < base.size(); ++i)
            area += Cross(base[i], base[(i + 1) % base.size()]);
        if (!(Length(area) > 0)) throw SceneError(at, "prism base has zero area");
        if (length == 0) throw SceneError(at, "prism length must be non-zero");
        const Vec3 d = Normalize(area) * -length;  // extruded against the base normal
        std::vector<std::vector<Vec3>> polys;
        polys.push_back(base);
        std::vector<Vec3> top;
        for (auto it = base.rbegin(); it != base.rend(); ++it) top.push_back(*it + d);
        polys.push_back(top);
        for (std::size_t i = 0; i < base.size(); ++i) {
            const Vec3& a = base[i];
            const Vec3& b = base[(i + 1) % base.size()];
            polys.push_back({a, a + d, b + d, b});
        }
        Emit(polys, at, stem);
    }

    Scene& scene_;
    MgfOptions options_;
    std::vector<fs::path> include_stack_;
    std::vector<std::vector<Xform>> xforms_;  // per level: every instance transform
    std::vector<std::string> objects_;
    NameMap<Vertex> vertices_;
    NameMap<Color> colors_;
    NameMap<MgfMaterial> materials_;
    Vertex unnamed_vertex_;
    Color unnamed_color_;
    std::unique_ptr<MgfMaterial> unnamed_material_;
    Vertex* vertex_ = nullptr;
    Color* color_ = nullptr;
    MgfMaterial* material_ = nullptr;
    std::string material_name_;
    std::vector<Vec3> face_, placed_, unique_;  // scratch polygons (no allocation per face)
    std::string surface_name_;                  // SurfaceName's cache
    std::uint64_t name_version_ = 1, name_cached_ = 0;
    std::unordered_map<std::string, std::vector<std::uint32_t>> made_;
    std::set<std::string> warned_;  // files and lines already warned about
    int transmission_materials_ = 0;
    int clamped_count_ = 0;
    std::string clamped_;
};

}  // namespace

void LoadMgfInto(const std::string& path, Scene& scene, const MgfOptions& options) {
    MgfLoader loader(scene, options);
    loader.root_ = path;
    loader.LoadFile(path, {});
    loader.Finish();
}

}  // namespace wavelux
