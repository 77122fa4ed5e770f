#include "pipeline/settings.h"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>

#include "scene/scene.h"
#include "util/error.h"

namespace wavelux {
namespace {

// The names of the pipeline's own choices, in enum order.
constexpr std::array<const char*, 4> kBasisNames{"haar", "f2", "m2", "m3"};
constexpr std::array<const char*, 4> kClusteringNames{"auto", "none", "isotropic", "oriented"};
constexpr std::array<const char*, 3> kTransportNames{"auto", "radiance", "radiosity"};
constexpr std::array<const char*, 2> kDirectionNames{"adaptive", "uniform"};
constexpr std::array<const char*, 2> kRenderNames{"gather", "display"};

std::string FormatReal(double v) {
    return fmt::format("{}", v);
}

// A finite real number, the whole of `text`.
std::optional<double> ParseReal(std::string_view text) {
    if (text.empty() || text.size() > 64) return std::nullopt;
    const std::string s(text);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
}

// A non-negative integer, the whole of `text` (a JSON number may carry ".0" or an exponent
// when it is integral).
std::optional<std::uint64_t> ParseInteger(std::string_view text) {
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec == std::errc() && end == text.data() + text.size()) return v;
    const std::optional<double> real = ParseReal(text);
    if (real && *real >= 0 && *real < 1.8e19 && std::floor(*real) == *real)
        return std::uint64_t(*real);
    return std::nullopt;
}

// An entry without its value's accessors.
SettingSpec Entry(std::string_view key, std::string_view flag, SettingType type, SettingScope scope,
                  std::string_view help) {
    SettingSpec s;
    s.key = key;
    s.flag = flag;
    s.type = type;
    s.scope = scope;
    s.help = help;
    return s;
}

template <auto Member>
SettingSpec Real(std::string_view key, std::string_view flag, SettingScope scope, double min,
                 bool min_open, double max, bool max_open, std::string_view help) {
    SettingSpec s = Entry(key, flag, SettingType::Real, scope, help);
    s.min = min;
    s.max = max;
    s.min_open = min_open;
    s.max_open = max_open;
    s.text = [](const SolveSettings& v) { return FormatReal(v.*Member); };
    s.assign = [](SolveSettings& v, std::string_view t) { v.*Member = *ParseReal(t); };
    return s;
}

template <auto Member>
SettingSpec Integer(std::string_view key, std::string_view flag, SettingScope scope, double min,
                    double max, std::string_view help) {
    SettingSpec s = Entry(key, flag, SettingType::Integer, scope, help);
    s.min = min;
    s.max = max;
    s.text = [](const SolveSettings& v) { return std::to_string(v.*Member); };
    s.assign = [](SolveSettings& v, std::string_view t) { v.*Member = *ParseInteger(t); };
    return s;
}

// A choice among the values of enum E named by `ToString`, 0 … count − 1.
template <auto Member, typename E, int Count>
SettingSpec Choice(std::string_view key, std::string_view flag, SettingScope scope,
                   std::string_view help) {
    SettingSpec s = Entry(key, flag, SettingType::Choice, scope, help);
    for (int i = 0; i < Count; ++i) s.choices.push_back(ToString(E(i)));
    s.text = [](const SolveSettings& v) { return std::string(ToString(v.*Member)); };
    s.assign = [](SolveSettings& v, std::string_view t) {
        for (int i = 0; i < Count; ++i)
            if (t == ToString(E(i))) v.*Member = E(i);
    };
    return s;
}

std::vector<SettingSpec> MakeTable() {
    using S = SolveSettings;
    constexpr SettingScope kSolve = SettingScope::Solve, kImage = SettingScope::Image;
    std::vector<SettingSpec> t;
    t.push_back(Choice<&S::basis, BasisKind, 4>(
        "basis", "--basis", kSolve,
        "element basis: haar (constant), f2 (flatlets: constant on 2×2 sub-squares), m2 "
        "(bilinear) or m3 (biquadratic multiwavelets)"));
    {
        SettingSpec o = Entry(
            "oracle", "--oracle", SettingType::Choice, kSolve,
            "refinement oracle: auto (bf for haar, interpolation for the others), bf (brightness "
            "× disc form-factor estimate), variation (brightness × variation of Lambert's point "
            "form factor over each end), interpolation (how well the receiver's basis "
            "reproduces the point-to-source transfer at test points, × brightness), ff (form "
            "factor only)");
        o.choices.push_back("auto");
        for (int i = 0; i < kOracleKindCount; ++i) o.choices.push_back(ToString(OracleKind(i)));
        o.text = [](const S& v) { return std::string(v.oracle ? ToString(*v.oracle) : "auto"); };
        o.assign = [](S& v, std::string_view text) {
            v.oracle.reset();
            for (int i = 0; i < kOracleKindCount; ++i)
                if (text == ToString(OracleKind(i))) v.oracle = OracleKind(i);
        };
        t.push_back(o);
    }
    t.push_back(Choice<&S::norm, ErrorNorm, 2>(
        "norm", "--norm", kSolve,
        "how a link error is made dimensionless: power (× receiver area ÷ total emitted "
        "power) or radiance (÷ brightest emitted radiosity)"));
    t.push_back(Real<&S::eps>("eps", "--eps", kSolve, 0, true, 10, false,
                              "oracle threshold ε; the final pass of the multigrid schedule"));
    t.push_back(Real<&S::min_area>(
        "min_area", "--min-area", kSolve, 0, false, 1, true,
        "smallest element area, relative to the scene's total area (RecursionLimit; partially "
        "visible links also stop here)"));
    t.push_back(Choice<&S::solver, SolverKind, 3>("solver", "--solver", kSolve,
                                                  "jacobi, gauss-seidel or southwell"));
    t.push_back(Real<&S::tolerance>(
        "tolerance", "--tolerance", kSolve, 0, true, 1, false,
        "stop when the largest change of any element's radiosity is below this fraction of "
        "the largest reflected radiosity"));
    t.push_back(Integer<&S::max_iterations>("max_iterations", "--max-iterations", kSolve, 1, 100000,
                                            "iteration limit per pass"));
    t.push_back(Integer<&S::visibility_rays>(
        "visibility_rays", "--visibility-rays", kSolve, 1, 256,
        "shadow rays per link (spread over the cells of the receiver's quadrature points)"));
    t.push_back(Integer<&S::multigrid>(
        "multigrid", "--multigrid", kSolve, 1, 8,
        "passes with ε·4^(n−1) … ε; each re-refines the existing links with the current "
        "solution"));
    t.push_back(Integer<&S::seed>("seed", "--seed", kSolve, 0, 18446744073709551615.0,
                                  "seed of every random choice (same seed, same numbers)"));
    t.push_back(Integer<&S::max_links>(
        "max_links", "--max-links", kSolve, 0, 1e12,
        "stop subdividing once the links plus the pairs still pending would reach this many "
        "(0: no limit); element splits overshoot it by at most 192; the report says so"));
    t.push_back(Real<&S::memory_budget>(
        "memory_budget", "--memory-budget", kSolve, 0, false, 1e6, false,
        "stop subdividing when the solve would need more than this many GB (0: no limit); "
        "refinement holds the previous pass's links, the new ones and the candidates, so the "
        "link cap is (budget − memory held before linking) ÷ (3 × bytes per link, costed with "
        "the largest link record), lowered before each multigrid pass by what the nodes and "
        "modules (glossy elements' directional rows) have grown by since (a pass keeps the "
        "links it starts with); the solve completes with the links it has and the report's "
        "`budget_reached` says so; a budget below what the scene already holds is refused"));
    t.push_back(Choice<&S::clustering, ClusteringMode, 4>(
        "clustering", "--clustering", kSolve,
        "volume clustering (*Clustering* below): none, isotropic, oriented, or auto (oriented "
        "above 300 surfaces; not with --solver southwell)"));
    t.push_back(Choice<&S::cluster_visibility, ClusterVisibility, 2>(
        "cluster_visibility", "--cluster-visibility", kSolve,
        "visibility of links with a cluster end: rays (exact Embree rays between sampled "
        "surface points) or volume (transmittance exp(−∫κ) through the OpenVDB density grid "
        "for links longer than 8 voxels, exact rays below)"));
    t.push_back(Choice<&S::transport, TransportMode, 3>(
        "transport", "--transport", kSolve,
        "radiance: glossy surfaces carry directional radiance (*Glossy radiance* below); "
        "radiosity: diffuse transport, glossy lobes appear only in the final gather; auto: "
        "radiance when a material is glossy and the basis is haar (otherwise radiosity, with a "
        "warning)"));
    t.push_back(Choice<&S::directions, DirectionMode, 2>(
        "directions", "--directions", kSolve,
        "glossy radiance per element: adaptive (directional Haar cells split where the solution "
        "needs them, *Glossy radiance* below) or uniform (every element keeps its surface's "
        "full directional grid)"));
    {
        SettingSpec o = Entry("importance", "--importance", SettingType::Choice, kSolve,
                              "on: view-dependent refinement for the scene camera (*Importance* "
                              "below); needs --multigrid ≥ 2");
        o.choices = {"off", "on"};
        o.text = [](const S& v) { return std::string(v.importance ? "on" : "off"); };
        o.assign = [](S& v, std::string_view text) { v.importance = text == "on"; };
        t.push_back(o);
    }
    t.push_back(Integer<&S::threads>("threads", "--threads", kImage, 0, 4096,
                                     "worker threads (0: all cores)"));
    t.push_back(Integer<&S::spp>("spp", "--spp", kImage, 1, 65536, "stratified samples per pixel"));
    t.push_back(Integer<&S::width>(
        "width", "--width", kImage, 0, 16384,
        "image width (0: the camera's; one of width and height keeps the camera's aspect)"));
    t.push_back(Integer<&S::height>("height", "--height", kImage, 0, 16384,
                                    "image height (0: the camera's)"));
    t.push_back(Choice<&S::render, RenderMode, 2>(
        "render", "--render", kImage,
        "gather: final gather (below); display: direct display of the element solution"));
    t.push_back(Choice<&S::gather_sources, GatherSources, 2>(
        "gather_sources", "--gather-sources", kImage,
        "links re-gathered at every pixel: from emitters (direct light; fast) or from all "
        "sources (every link; several times slower, more accurate indirect light at "
        "contacts)"));
    t.push_back(Integer<&S::gather_rays>(
        "gather_rays", "--gather-rays", kImage, 1, 64,
        "fresh shadow rays per sample, shared among the re-gathered links in proportion to "
        "their strength"));
    t.push_back(Real<&S::gather_threshold>(
        "gather_threshold", "--gather-threshold", kImage, 0, false, 1, false,
        "fully visible re-gathered links carrying less than this fraction of an element's "
        "gathered irradiance use the visibility stored on the link instead of fresh rays "
        "(partially visible and occluded links always get fresh rays, so penumbrae do not "
        "show the mesh)"));
    t.push_back(Integer<&S::specular_depth>(
        "specular_depth", "--specular-depth", kImage, 0, kMaxSpecularDepth,
        "reflections of sharp glossy lobes (narrower than the finest directional grid "
        "resolves) the final gather traces per path; beyond them a sharp lobe is integrated "
        "over the link sources like the others"));
    t.push_back(Real<&S::exposure>("exposure", "--exposure", kImage, -64, false, 64, false,
                                   "exposure of the PNG preview in stops"));
    t.push_back(Integer<&S::lightmap_texels>(
        "lightmap_texels", "--lightmap-texels", kImage, 0, std::uint64_t(1) << 28,
        "texels of all lightmap pages written by --export-gltf-lightmaps, gutters included "
        "(0: 2^20, or 100 a surface in larger scenes; baked with --spp samples each, by the "
        "final gather when --render gather)"));
    constexpr SettingScope kReference = SettingScope::Reference;
    t.push_back(Integer<&S::max_depth>("max_depth", "--max-depth", kReference, 1, 4096,
                                       "maximum number of bounces per path"));
    t.push_back(Integer<&S::rr_depth>("rr_depth", "--rr-depth", kReference, 0, 4096,
                                      "bounces before Russian roulette"));
    return t;
}

}  // namespace

const char* ToString(BasisKind basis) {
    return kBasisNames[std::size_t(basis)];
}
const char* ToString(ClusteringMode mode) {
    return kClusteringNames[std::size_t(mode)];
}
const char* ToString(TransportMode mode) {
    return kTransportNames[std::size_t(mode)];
}
const char* ToString(DirectionMode mode) {
    return kDirectionNames[std::size_t(mode)];
}
const char* ToString(RenderMode mode) {
    return kRenderNames[std::size_t(mode)];
}

std::span<const SettingSpec> SettingTable() {
    static const std::vector<SettingSpec> table = MakeTable();
    return table;
}

const SettingSpec* FindSetting(std::string_view key) {
    for (const SettingSpec& s : SettingTable())
        if (s.key == key) return &s;
    return nullptr;
}

std::string SettingSpec::RangeText() const {
    switch (type) {
        case SettingType::Real:
            return fmt::format("{}{}, {}{}", min_open ? "(" : "[", FormatReal(min), FormatReal(max),
                               max_open ? ")" : "]");
        case SettingType::Integer:
            return fmt::format(
                "{} … {}", std::uint64_t(min),
                max >= 1.8e19 ? std::string("2⁶⁴ − 1") : std::to_string(std::uint64_t(max)));
        case SettingType::Choice: {
            std::string out;
            for (std::size_t i = 0; i < choices.size(); ++i) {
                if (i > 0) out += i + 1 == choices.size() ? " or " : ", ";
                out += choices[i];
            }
            return out;
        }
    }
    return {};
}

std::string SettingSpec::Check(std::string_view text) const {
    auto shown = [&] { return std::string(text.substr(0, 40)) + (text.size() > 40 ? "…" : ""); };
    switch (type) {
        case SettingType::Real: {
            const std::optional<double> v = ParseReal(text);
            if (!v) return "expected a finite number (got '" + shown() + "')";
            const bool below = min_open ? !(*v > min) : !(*v >= min);
            const bool above = max_open ? !(*v < max) : !(*v <= max);
            if (below || above) return "must be in " + RangeText() + " (got " + shown() + ")";
            return {};
        }
        case SettingType::Integer: {
            const std::optional<std::uint64_t> v = ParseInteger(text);
            if (!v) {
                const std::optional<double> real = ParseReal(text);
                if (real && (*real < min || *real > max))
                    return "must be an integer in " + RangeText() + " (got " + shown() + ")";
                return "expected an integer in " + RangeText() + " (got '" + shown() + "')";
            }
            if (double(*v) < min || double(*v) > max)
                return "must be an integer in " + RangeText() + " (got " + shown() + ")";
            return {};
        }
        case SettingType::Choice:
            for (std::string_view c : choices)
                if (c == text) return {};
            return "must be " + RangeText() + " (got '" + shown() + "')";
    }
    return {};
}

void ApplySetting(SolveSettings& settings, const SettingSpec& spec, std::string_view text,
                  std::string_view where) {
    const std::string problem = spec.Check(text);
    if (!problem.empty()) throw SettingsError(std::string(where) + ": " + problem);
    spec.assign(settings, text);
}

void ApplySolverBlock(SolveSettings& settings, const Scene& scene) {
    for (const SceneSetting& entry : scene.solver_settings) {
        const SourceLocation where{scene.source, 0, "/solver/" + entry.key};
        const SettingSpec* spec = FindSetting(entry.key);
        if (!spec) {
            std::string known;
            for (const SettingSpec& s : SettingTable())
                if (s.scope == SettingScope::Solve)
                    known += (known.empty() ? "" : ", ") + std::string(s.key);
            throw SceneError(where, "unknown solver setting (expected one of " + known + ")");
        }
        if (spec->scope != SettingScope::Solve)
            throw SceneError(where, "a setting of the image, not of the solve: give it as " +
                                        std::string(spec->flag) + " on the command line");
        const bool numeric = spec->type != SettingType::Choice;
        if (numeric && entry.kind != SceneSetting::Kind::Number)
            throw SceneError(where, "expected a number");
        if (!numeric && entry.kind != SceneSetting::Kind::String)
            throw SceneError(where, "expected a string (" + spec->RangeText() + ")");
        const std::string problem = spec->Check(entry.value);
        if (!problem.empty()) throw SceneError(where, problem);
        spec->assign(settings, entry.value);
    }
}

void CheckCombinations(const SolveSettings& s) {
    if (s.importance && s.multigrid < 2)
        throw SettingsError("--importance on needs --multigrid 2 or more");
    if (s.solver == SolverKind::Southwell &&
        (s.clustering == ClusteringMode::Isotropic || s.clustering == ClusteringMode::Oriented))
        throw SettingsError(
            "--solver southwell does not support clustering (use jacobi or gauss-seidel, or "
            "--clustering none)");
}

std::string SettingsMarkdown() {
    const SolveSettings defaults;
    std::string out = "| option | default | range | meaning |\n| --- | --- | --- | --- |\n";
    for (const SettingSpec& s : SettingTable())
        if (s.scope != SettingScope::Reference)
            out += fmt::format("| `{}` | `{}` | {} | {} |\n", s.flag, s.text(defaults),
                               s.RangeText(), s.help);
    return out;
}

Camera ImageCamera(const SolveSettings& settings, const Scene& scene) {
    const Camera camera = WithImageSize(scene.camera, int(settings.width), int(settings.height));
    if (std::uint64_t(camera.width) * std::uint64_t(camera.height) > kMaxImagePixels)
        throw SettingsError(fmt::format("an image of {} × {} pixels is more than the {} allowed",
                                        camera.width, camera.height, kMaxImagePixels));
    return camera;
}

}  // namespace wavelux
