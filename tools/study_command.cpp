// `wavelux study clustering SCENE... [--eps E1,E2,...] [--reference FILE]...`: the error and
// cost of volume clustering (issue 6). Every scene is solved at every ε three ways — no
// clustering, isotropic clusters, oriented clusters — with the solve defaults otherwise, and
// each run is compared against a reference:
//   REPORT.json  a `wavelux solve --report`: per-surface radiance, matched by surface index;
//   IMAGE.exr    an image of the scene camera: each run is rendered by final gather and compared
//                by relative RMSE;
//   (none)       a fine solve at min(ε)/4, unclustered when the scene is small enough for it,
//                oriented otherwise.
// Per-surface errors are |L − L_ref| / L_ref of the RGB-mean radiance over the surfaces whose
// reference radiance is above 1e-6 × the largest. Outputs: a Markdown table, all numbers as
// JSON, and two log-log plots (error vs time; links vs k, or vs ε for a single scene).

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "io/atomic_file.h"
#include "io/exr.h"
#include "io/png.h"
#include "plot.h"
#include "render/final_gather.h"
#include "render/image_metrics.h"
#include "scene_json.h"
#include "solve_pipeline.h"
#include "terminal.h"
#include "util/error.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/timer.h"

namespace wavelux::tools {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kModes[] = {"none", "isotropic", "oriented"};
constexpr const char* kDefaultEps = "1e-4,3e-5";
constexpr std::size_t kDefaultMaxUnclustered = 20000;
// Surfaces whose reference radiance is at most this fraction of the largest are not compared
// (relative errors of black surfaces are meaningless).
constexpr double kDarkSurfaceFraction = 1e-6;
// The default reference is solved at this fraction of the smallest ε of the sweep.
constexpr double kReferenceEpsFactor = 0.25;
// Final gather of each run against an image reference: modest, like `solve`'s defaults.
constexpr int kGatherSpp = 4;
constexpr int kGatherShadowRays = 8;

struct StudyOptions {
    std::vector<std::string> scenes;
    std::string eps = kDefaultEps;
    std::vector<std::string> references;
    std::string out = "clustering_study";
    std::size_t max_unclustered = kDefaultMaxUnclustered;
    int threads = 0;
    bool quiet = false;
};

// JSON numbers cannot be NaN or infinite; those become null.
json Number(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}

std::vector<double> ParseEpsList(const std::string& text) {
    std::vector<double> out;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        std::string item = text.substr(start, comma - start);
        item.erase(0, item.find_first_not_of(" \t"));
        item.erase(item.find_last_not_of(" \t") + 1);
        double v = 0;
        const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
        if (item.empty() || ec != std::errc() || end != item.data() + item.size())
            throw SettingsError(fmt::format(
                "--eps: '{}' is not a number (expected a comma-separated list such as {})", item,
                kDefaultEps));
        if (!(v > 0 && v < 1))
            throw SettingsError(fmt::format("--eps: {} is outside (0, 1)", item));
        if (std::find(out.begin(), out.end(), v) != out.end())
            throw SettingsError(fmt::format("--eps: {} is listed twice", item));
        out.push_back(v);
        start = comma + 1;
    }
    std::sort(out.begin(), out.end(), std::greater<>());  // coarse to fine
    return out;
}

// ---- references -----------------------------------------------------------------------------

enum class ReferenceKind { Report, Image, FineUnclustered, FineOriented };

struct SceneReference {
    ReferenceKind kind = ReferenceKind::FineUnclustered;
    std::string file;
    std::vector<double> radiance;  // per surface, RGB mean (all kinds but Image)
    Image image;                   // Image
    // Fine solves: what the reference cost.
    double eps = 0, seconds = 0;
    std::size_t links = 0;

    bool per_surface() const { return kind != ReferenceKind::Image; }
    std::string Describe() const {
        switch (kind) {
            case ReferenceKind::Report:
                return fmt::format("the solve report `{}` (per-surface radiance)", file);
            case ReferenceKind::Image:
                return fmt::format(
                    "the image `{}` ({}x{}); each run was rendered by final gather at {} spp and "
                    "compared by relative RMSE and mean absolute relative error",
                    file, image.width, image.height, kGatherSpp);
            case ReferenceKind::FineUnclustered:
            case ReferenceKind::FineOriented:
                return fmt::format(
                    "a fine {} solve at ε = {:g} ({} links, {:.2f} s)",
                    kind == ReferenceKind::FineUnclustered ? "unclustered" : "oriented-cluster",
                    eps, links, seconds);
        }
        return "?";
    }
    const char* KindName() const {
        switch (kind) {
            case ReferenceKind::Report:
                return "report";
            case ReferenceKind::Image:
                return "image";
            case ReferenceKind::FineUnclustered:
                return "fine_unclustered";
            case ReferenceKind::FineOriented:
                return "fine_oriented";
        }
        return "?";
    }
};

json ReadJsonFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SettingsError(fmt::format("--reference {}: cannot open", path));
    std::ostringstream text;
    text << in.rdbuf();
    try {
        return json::parse(text.str());
    } catch (const json::parse_error& e) {
        throw SceneError({path, 0, ""}, fmt::format("not valid JSON ({})", e.what()));
    }
}

// The per-surface RGB-mean radiance of a `wavelux solve --report`, by surface index.
std::vector<double> ReadReportRadiance(const std::string& path, const Scene& scene) {
    const json j = ReadJsonFile(path);
    if (!j.is_object() || !j.contains("surfaces") || !j["surfaces"].is_array())
        throw SceneError({path, 0, "/surfaces"},
                         "not a `wavelux solve --report` file: no \"surfaces\" array");
    const json& surfaces = j["surfaces"];
    if (surfaces.size() != scene.surfaces.size())
        throw SettingsError(fmt::format(
            "--reference {} has {} surfaces but {} has {}: the report is from a different scene",
            path, surfaces.size(), scene.source, scene.surfaces.size()));
    std::vector<double> out(surfaces.size(), 0.0);
    std::vector<bool> seen(surfaces.size(), false);
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
        const json& s = surfaces[k];
        const std::string at = fmt::format("/surfaces/{}", k);
        if (!s.is_object() || !s.contains("index") || !s["index"].is_number_unsigned())
            throw SceneError({path, 0, at + "/index"}, "expected a non-negative integer");
        const auto index = s["index"].get<std::uint64_t>();
        if (index >= out.size())
            throw SceneError(
                {path, 0, at + "/index"},
                fmt::format("surface index {} out of range (the scene has {})", index, out.size()));
        if (seen[index])
            throw SceneError({path, 0, at + "/index"},
                             fmt::format("surface index {} appears twice", index));
        seen[index] = true;
        if (!s.contains("radiance") || !s["radiance"].is_array() || s["radiance"].size() != 3)
            throw SceneError({path, 0, at + "/radiance"}, "expected an array of 3 numbers");
        double sum = 0;
        for (int c = 0; c < 3; ++c) {
            const json& v = s["radiance"][std::size_t(c)];
            if (!v.is_number() || !std::isfinite(v.get<double>()))
                throw SceneError({path, 0, fmt::format("{}/radiance/{}", at, c)},
                                 "expected a finite number");
            sum += v.get<double>();
        }
        out[index] = sum / 3.0;
    }
    return out;
}

SceneReference ReadReference(const std::string& path, const Scene& scene) {
    SceneReference ref;
    ref.file = path;
    if (!fs::is_regular_file(path))
        throw SettingsError(fmt::format("--reference {}: no such file", path));
    const std::string ext = fs::path(path).extension().string();
    if (ext == ".json") {
        ref.kind = ReferenceKind::Report;
        ref.radiance = ReadReportRadiance(path, scene);
    } else if (ext == ".exr") {
        ref.kind = ReferenceKind::Image;
        try {
            ref.image = ReadExr(path);
        } catch (const IoError& e) {
            throw SettingsError(fmt::format("--reference: {}", e.what()));
        }
        const Camera& cam = scene.camera;
        if (ref.image.width != cam.width || ref.image.height != cam.height)
            throw SettingsError(fmt::format(
                "--reference {} is {}x{} but the camera of {} renders {}x{}: the image is not of "
                "this scene's camera",
                path, ref.image.width, ref.image.height, scene.source, cam.width, cam.height));
    } else {
        throw SettingsError(fmt::format(
            "--reference {}: expected a solve report (.json) or an image (.exr)", path));
    }
    return ref;
}

// k² in short form for the skip notes: "4.0e8".
std::string PairCount(std::size_t k) {
    const std::string s = fmt::format("{:.1e}", double(k) * double(k));
    const auto e = s.find('e');
    std::string exp = s.substr(e + 1);
    const bool neg = exp[0] == '-';
    exp.erase(0, exp.find_first_not_of("+-0"));
    return s.substr(0, e) + "e" + (neg ? "-" : "") + (exp.empty() ? "0" : exp);
}

// ---- runs -----------------------------------------------------------------------------------

// Lets VmHWM restart from the current RSS so each run's peak is its own (Linux; elsewhere the
// peak stays process-wide).
void ResetPeakRssMark() {
    if (std::FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
        std::fputs("5", f);
        std::fclose(f);
    }
}

std::vector<double> MeanRadiance(const SolveRun& run) {
    std::vector<double> out(run.scene.surfaces.size());
    for (std::uint32_t i = 0; i < out.size(); ++i)
        out[i] = double(run.system->solution().Average(i).Average()) / std::numbers::pi;
    return out;
}

struct Errors {
    double rms = std::numeric_limits<double>::quiet_NaN();
    double max = std::numeric_limits<double>::quiet_NaN();
    double area_mean = std::numeric_limits<double>::quiet_NaN();  // image: MARE
    std::size_t compared = 0, skipped = 0;                        // surfaces or pixels
};

Errors SurfaceErrors(const std::vector<double>& test, const std::vector<double>& ref,
                     const Scene& scene) {
    Errors e;
    double peak = 0;
    for (double r : ref) peak = std::max(peak, r);
    const double floor = kDarkSurfaceFraction * peak;
    double sum2 = 0, sum_area = 0, sum_area_e = 0, max = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        if (!(ref[i] > floor)) {
            ++e.skipped;
            continue;
        }
        const double rel = std::abs(test[i] - ref[i]) / ref[i];
        const double area = scene.surfaces[i].area;
        sum2 += rel * rel;
        max = std::max(max, rel);
        sum_area += area;
        sum_area_e += area * rel;
        ++e.compared;
    }
    if (e.compared > 0) {
        e.rms = std::sqrt(sum2 / double(e.compared));
        e.max = max;
        e.area_mean = sum_area > 0 ? sum_area_e / sum_area : 0.0;
    }
    return e;
}

struct RunRow {
    double eps = 0;
    std::string mode;
    bool skipped = false;
    std::string skip_reason;
    std::size_t elements = 0, links = 0, surface_links = 0, cluster_links = 0, clusters = 0;
    json links_by_kind;
    std::map<std::string, double> times;
    std::uint64_t peak_rss = 0;
    int iterations = 0;
    bool converged = false, budget_reached = false;
    double residual = 0;
    Errors errors;
    double render_seconds = 0;
};

struct SceneStudy {
    std::string spec;
    Scene scene;
    SceneReference reference;
    bool fine_reference = true;  // no --reference (or "auto"): a fine solve
    std::vector<RunRow> rows;
};

SolveSettings StudySettings(double eps, const std::string& clustering) {
    SolveSettings s;  // the defaults of `wavelux solve`
    s.eps = eps;
    s.clustering = clustering;
    s.oracle = ResolveOracleName(s.oracle, s.basis);
    return s;
}

SolveRun TimedSolve(const Scene& scene, const SolveSettings& settings, Interrupter* progress,
                    double& seconds) {
    Timer t;
    SolveRun run = RunSolveOnScene(Scene(scene), settings, progress);
    seconds = t.Seconds();
    return run;
}

void ComputeFineReference(SceneStudy& st, double min_eps, std::size_t max_unclustered,
                          Interrupter* progress) {
    SceneReference& ref = st.reference;
    const bool unclustered = st.scene.surfaces.size() <= max_unclustered;
    ref.kind = unclustered ? ReferenceKind::FineUnclustered : ReferenceKind::FineOriented;
    ref.eps = kReferenceEpsFactor * min_eps;
    Log::Info("{}: reference solve ({}, ε = {:g})", st.scene.source,
              unclustered ? "unclustered" : "oriented clusters", ref.eps);
    const SolveRun run = TimedSolve(
        st.scene, StudySettings(ref.eps, unclustered ? "none" : "oriented"), progress, ref.seconds);
    ref.links = run.system->links().size();
    ref.radiance = MeanRadiance(run);
}

RunRow StudyRun(const SceneStudy& st, double eps, const std::string& mode,
                std::size_t max_unclustered, Interrupter* progress) {
    RunRow row;
    row.eps = eps;
    row.mode = mode;
    const std::size_t k = st.scene.surfaces.size();
    if (mode == "none" && k > max_unclustered) {
        row.skipped = true;
        row.skip_reason = fmt::format("k = {} > --max-unclustered {} (k² = {} pairs)", k,
                                      max_unclustered, PairCount(k));
        return row;
    }
    ResetPeakRssMark();
    double seconds = 0;
    SolveRun run = TimedSolve(st.scene, StudySettings(eps, mode), progress, seconds);
    const RadiositySystem& sys = *run.system;
    row.elements = sys.hierarchy().size();
    row.links = sys.links().size();
    row.links_by_kind = json::object();
    for (int kind = 0; kind < kLinkKindCount; ++kind) {
        const std::size_t n = sys.links().CountKind(LinkKind(kind));
        row.links_by_kind[ToString(LinkKind(kind))] = n;
        if (LinkKind(kind) == LinkKind::Surface) row.surface_links += n;
        if (LinkKind(kind) == LinkKind::Cluster || LinkKind(kind) == LinkKind::ClusterSelf)
            row.cluster_links += n;
    }
    row.clusters = run.clusters ? run.clusters->cluster_count() : 0;
    row.times = run.times;
    for (const char* phase : {"bvh", "clustering", "linking", "refinement", "solve"})
        row.times.try_emplace(phase, 0.0);
    row.times["total"] = seconds;
    row.peak_rss = PeakRssBytes();
    row.iterations = run.result.total_iterations;
    row.converged = run.result.converged;
    row.budget_reached = run.result.budget_reached;
    row.residual = run.result.last.residual;

    const SceneReference& ref = st.reference;
    if (ref.per_surface()) {
        row.errors = SurfaceErrors(MeanRadiance(run), ref.radiance, st.scene);
    } else {
        Timer render;
        FinalGatherSettings gs;
        gs.spp = kGatherSpp;
        gs.shadow_rays = kGatherShadowRays;
        gs.seed = run.settings.seed;
        const FinalGatherImages img =
            RenderFinalGather(sys, *run.visibility, run.scene.camera, gs, progress);
        row.render_seconds = render.Seconds();
        const ImageComparison cmp = CompareImages(img.image, ref.image);
        row.errors.rms = cmp.overall.relative_rmse;
        row.errors.area_mean = cmp.overall.mean_abs_relative_error;
        row.errors.compared = cmp.pixels;
        row.errors.skipped = cmp.nonfinite_pixels;
    }
    Log::Info("{}: ε {:g} {}: {} links, {:.2f} s, error {:.3g}", st.scene.source, eps, mode,
              row.links, seconds, row.errors.rms);
    return row;
}

// ---- outputs --------------------------------------------------------------------------------

std::string Percent(double v) {
    if (!std::isfinite(v)) return "–";
    const double p = 100.0 * v;
    return p >= 100 ? fmt::format("{:.0f}%", p) : fmt::format("{:#.3g}%", p);
}

// A Markdown table with columns padded for reading in a terminal too; the first
// `left_columns` are left-aligned, the others right-aligned. A row with fewer cells than the
// header is a note row: its last cell is not padded (and does not widen its column) and the
// missing cells stay empty.
std::string MarkdownTable(const std::vector<std::string>& header,
                          const std::vector<std::vector<std::string>>& rows,
                          std::size_t left_columns) {
    auto len = [](const std::string& s) {  // code points, for ε, ² and –
        std::size_t n = 0;
        for (unsigned char c : s) n += (c & 0xC0) != 0x80;
        return n;
    };
    std::vector<std::size_t> width(header.size(), 3);
    for (std::size_t c = 0; c < header.size(); ++c) width[c] = std::max(width[c], len(header[c]));
    for (const auto& r : rows) {
        const std::size_t padded = r.size() < header.size() ? r.size() - 1 : r.size();
        for (std::size_t c = 0; c < padded && c < width.size(); ++c)
            width[c] = std::max(width[c], len(r[c]));
    }
    auto cell = [&](const std::string& s, std::size_t c) {
        const std::string pad(width[c] - std::min(width[c], len(s)), ' ');
        return c < left_columns ? s + pad : pad + s;
    };
    std::string out = "|";
    for (std::size_t c = 0; c < header.size(); ++c) out += " " + cell(header[c], c) + " |";
    out += "\n|";
    for (std::size_t c = 0; c < header.size(); ++c)
        out += c < left_columns ? " " + std::string(width[c], '-') + " |"
                                : " " + std::string(width[c] - 1, '-') + ": |";
    out += "\n";
    for (const auto& r : rows) {
        out += "|";
        const bool note = r.size() < header.size();
        for (std::size_t c = 0; c < r.size(); ++c)
            out += " " + (note && c + 1 == r.size() ? r[c] : cell(r[c], c)) + " |";
        for (std::size_t c = r.size(); c < header.size(); ++c) out += " |";
        out += "\n";
    }
    return out;
}

std::string SceneMarkdown(const SceneStudy& st, std::size_t max_unclustered) {
    const std::size_t k = st.scene.surfaces.size();
    const bool per_surface = st.reference.per_surface();
    std::string md = fmt::format("## {} (k = {} surfaces)\n\n", st.scene.source, k);
    md += "Reference: " + st.reference.Describe() + ". ";
    std::size_t skipped = 0;
    for (const RunRow& r : st.rows) skipped += r.skipped;
    if (skipped > 0)
        md += fmt::format(
            "Skipped: {}, since k = {} exceeds --max-unclustered {} (k² = {} surface pairs).",
            skipped == 1 ? std::string("the unclustered run")
                         : fmt::format("the {} unclustered runs", skipped),
            k, max_unclustered, PairCount(k));
    else
        md += "Nothing was skipped.";
    if (per_surface) {
        const Errors* any = nullptr;
        for (const RunRow& r : st.rows)
            if (!r.skipped) any = &r.errors;
        if (any && any->skipped > 0)
            md += fmt::format(
                " {} surface{} with reference radiance ≤ {:g} × the largest {} not compared.",
                any->skipped, any->skipped == 1 ? "" : "s", kDarkSurfaceFraction,
                any->skipped == 1 ? "is" : "are");
    }
    md += "\n\n";

    std::vector<std::string> header = {"ε",          "mode",         "k",        "links",
                                       "surface",    "cluster",      "elements", "clustering s",
                                       "linking s",  "refinement s", "solve s",  "total s",
                                       "peak RSS MB"};
    if (per_surface) {
        header.insert(header.end(), {"RMS err", "max err", "area-wt err"});
    } else {
        header.insert(header.end(), {"image rel. RMSE", "image MARE", "render s"});
    }
    std::vector<std::vector<std::string>> rows;
    for (const RunRow& r : st.rows) {
        if (r.skipped) {
            rows.push_back({fmt::format("{:g}", r.eps), r.mode, std::to_string(k),
                            fmt::format("skipped (k² = {} pairs)", PairCount(k))});
            continue;
        }
        auto sec = [&](const char* phase) -> std::string {
            if (std::string_view(phase) == "clustering" && r.mode == "none") return "–";
            const auto it = r.times.find(phase);
            const double v = it == r.times.end() ? 0.0 : it->second;
            return v >= 100 ? fmt::format("{:.0f}", v) : fmt::format("{:.3g}", v);
        };
        std::vector<std::string> row = {fmt::format("{:g}", r.eps),
                                        r.mode,
                                        std::to_string(k),
                                        std::to_string(r.links),
                                        std::to_string(r.surface_links),
                                        std::to_string(r.cluster_links),
                                        std::to_string(r.elements),
                                        sec("clustering"),
                                        sec("linking"),
                                        sec("refinement"),
                                        sec("solve"),
                                        sec("total"),
                                        fmt::format("{:.0f}", double(r.peak_rss) / 1e6)};
        if (per_surface)
            row.insert(row.end(),
                       {Percent(r.errors.rms), Percent(r.errors.max), Percent(r.errors.area_mean)});
        else
            row.insert(row.end(), {Percent(r.errors.rms), Percent(r.errors.area_mean),
                                   fmt::format("{:.2f}", r.render_seconds)});
        rows.push_back(row);
    }
    md += MarkdownTable(header, rows, 2);
    return md;
}

std::string StudyMarkdown(const std::vector<SceneStudy>& studies, const std::vector<double>& eps,
                          std::size_t max_unclustered) {
    const SolveSettings d = StudySettings(eps.front(), "none");
    std::string eps_list;
    for (double e : eps) eps_list += (eps_list.empty() ? "" : ", ") + fmt::format("{:g}", e);
    std::string md = "# Clustering study\n\n";
    md += fmt::format(
        "`wavelux study clustering`: every scene at ε = {} with clustering none (unclustered), "
        "isotropic and oriented; all other settings are the `wavelux solve` defaults (basis {}, "
        "oracle {}, norm {}, solver {}, min-area {:g}, {} visibility rays, multigrid {}, cluster "
        "visibility {}).\n\n",
        eps_list, d.basis, d.oracle, d.norm, d.solver, d.min_area, d.visibility_rays,
        d.multigrid_levels, d.cluster_visibility);
    md += fmt::format(
        "Columns: k = input surfaces; links total and by kind (surface = element–element, "
        "cluster = links with a cluster at either end, including cluster self-links); times in "
        "seconds per phase (total also includes building the BVH); peak RSS = the process's "
        "high-water mark (VmHWM), reset before each run where Linux allows it, otherwise the "
        "process-wide peak so far. Per-surface errors are |L − L_ref| / L_ref of the RGB-mean "
        "radiance over the surfaces whose reference radiance is above {:g} × the largest: "
        "RMS over surfaces, maximum, and the area-weighted mean.\n\n",
        kDarkSurfaceFraction);
    for (const SceneStudy& st : studies) md += SceneMarkdown(st, max_unclustered) + "\n";
    return md;
}

json StudyJson(const std::vector<SceneStudy>& studies, const std::vector<double>& eps,
               const StudyOptions& opt) {
    json j;
    j["wavelux_version"] = "0.1.0";
    j["study"] = "clustering";
    j["eps"] = eps;
    j["modes"] = {"none", "isotropic", "oriented"};
    j["max_unclustered"] = opt.max_unclustered;
    j["threads"] = opt.threads;
    j["dark_surface_fraction"] = kDarkSurfaceFraction;
    j["settings"] = SettingsJson(StudySettings(eps.front(), "none"));
    j["peak_rss_note"] = "process VmHWM, reset before each run where the kernel allows it";
    json scenes = json::array();
    for (const SceneStudy& st : studies) {
        json s;
        s["scene"] = st.scene.source;
        s["spec"] = st.spec;
        s["surfaces"] = st.scene.surfaces.size();
        s["stats"] = SceneStatsJson(st.scene);
        const SceneReference& ref = st.reference;
        json r = {{"kind", ref.KindName()}, {"description", ref.Describe()}};
        if (!ref.file.empty()) r["file"] = ref.file;
        if (ref.kind == ReferenceKind::FineUnclustered || ref.kind == ReferenceKind::FineOriented)
            r.update({{"eps", ref.eps}, {"links", ref.links}, {"seconds", ref.seconds}});
        if (ref.kind == ReferenceKind::Image)
            r.update({{"width", ref.image.width},
                      {"height", ref.image.height},
                      {"gather_spp", kGatherSpp},
                      {"gather_shadow_rays", kGatherShadowRays}});
        s["reference"] = r;
        json runs = json::array();
        for (const RunRow& row : st.rows) {
            json o = {{"eps", row.eps}, {"mode", row.mode}, {"skipped", row.skipped}};
            if (row.skipped) {
                o["skip_reason"] = row.skip_reason;
                runs.push_back(o);
                continue;
            }
            o["elements"] = row.elements;
            o["links"] = {{"total", row.links},
                          {"surface", row.surface_links},
                          {"cluster", row.cluster_links},
                          {"by_kind", row.links_by_kind}};
            o["clusters"] = row.clusters;
            o["times"] = row.times;
            o["peak_rss_bytes"] = row.peak_rss;
            o["iterations"] = row.iterations;
            o["converged"] = row.converged;
            o["budget_reached"] = row.budget_reached;
            o["residual"] = Number(row.residual);
            if (ref.per_surface())
                o["error"] = {{"kind", "surfaces"},
                              {"rms", Number(row.errors.rms)},
                              {"max", Number(row.errors.max)},
                              {"area_weighted_mean", Number(row.errors.area_mean)},
                              {"surfaces_compared", row.errors.compared},
                              {"surfaces_skipped", row.errors.skipped}};
            else
                o["error"] = {{"kind", "image"},
                              {"relative_rmse", Number(row.errors.rms)},
                              {"mean_abs_relative_error", Number(row.errors.area_mean)},
                              {"pixels_compared", row.errors.compared},
                              {"nonfinite_pixels", row.errors.skipped},
                              {"render_seconds", row.render_seconds}};
            runs.push_back(o);
        }
        s["runs"] = runs;
        scenes.push_back(s);
    }
    j["scenes"] = scenes;
    return j;
}

std::vector<PlotLegendEntry> ModeLegend(bool with_markers) {
    std::vector<PlotLegendEntry> legend;
    for (std::size_t m = 0; m < std::size(kModes); ++m)
        legend.push_back({kModes[m], PlotPaletteColor(m),
                          with_markers ? PlotPaletteMarker(m) : PlotMarker::None, true});
    return legend;
}

// Per-surface (or image) RMS error against total seconds: one polyline per scene and mode, in
// the order of ε (coarse to fine).
PlotSpec ErrorVsTimePlot(const std::vector<SceneStudy>& studies) {
    PlotSpec p;
    bool surfaces = false, images = false;
    for (const SceneStudy& st : studies) (st.reference.per_surface() ? surfaces : images) = true;
    p.title = "Clustering study: error vs time";
    p.x_label = "total solve time (s)";
    p.y_label = images && !surfaces   ? "image relative RMSE"
                : surfaces && !images ? "per-surface RMS relative error"
                                      : "RMS relative error (surfaces or image)";
    const bool many = studies.size() > 1;
    p.legend = ModeLegend(!many);
    for (std::size_t s = 0; s < studies.size(); ++s) {
        for (std::size_t m = 0; m < std::size(kModes); ++m) {
            PlotSeries series;
            series.color = PlotPaletteColor(m);
            series.marker = many ? PlotPaletteMarker(s) : PlotPaletteMarker(m);
            for (const RunRow& r : studies[s].rows)
                if (!r.skipped && r.mode == kModes[m])
                    series.points.push_back({r.times.at("total"), r.errors.rms});
            p.series.push_back(series);
        }
        if (many)
            p.legend.push_back(
                {studies[s].scene.source, {110, 110, 110}, PlotPaletteMarker(s), false});
    }
    return p;
}

// Links against k (one polyline per mode and ε, over the scenes by k), or against ε for a
// single scene.
PlotSpec LinksPlot(const std::vector<SceneStudy>& studies, const std::vector<double>& eps) {
    PlotSpec p;
    p.y_label = "links";
    if (studies.size() == 1) {
        p.title = "Clustering study: links vs " + std::string("\u03B5");
        p.x_label = "\u03B5 (oracle threshold)";
        p.legend = ModeLegend(true);
        for (std::size_t m = 0; m < std::size(kModes); ++m) {
            PlotSeries series;
            series.color = PlotPaletteColor(m);
            series.marker = PlotPaletteMarker(m);
            for (const RunRow& r : studies[0].rows)
                if (!r.skipped && r.mode == kModes[m])
                    series.points.push_back({r.eps, double(r.links)});
            p.series.push_back(series);
        }
        return p;
    }
    p.title = "Clustering study: links vs k";
    p.x_label = "k (input surfaces)";
    p.legend = ModeLegend(eps.size() == 1);
    for (std::size_t e = 0; e < eps.size(); ++e) {
        for (std::size_t m = 0; m < std::size(kModes); ++m) {
            PlotSeries series;
            series.color = PlotPaletteColor(m);
            series.marker = eps.size() == 1 ? PlotPaletteMarker(m) : PlotPaletteMarker(e);
            for (const SceneStudy& st : studies)
                for (const RunRow& r : st.rows)
                    if (!r.skipped && r.mode == kModes[m] && r.eps == eps[e])
                        series.points.push_back(
                            {double(st.scene.surfaces.size()), double(r.links)});
            std::sort(series.points.begin(), series.points.end(),
                      [](const PlotPoint& a, const PlotPoint& b) { return a.x < b.x; });
            p.series.push_back(series);
        }
        if (eps.size() > 1)
            p.legend.push_back({fmt::format("\u03B5 = {:g}", eps[e]),
                                {110, 110, 110},
                                PlotPaletteMarker(e),
                                false});
    }
    return p;
}

// Creates the output directory (if needed) and checks that files can be created in it; a
// directory this created is removed again unless Keep() is called.
class OutputDirectory {
  public:
    explicit OutputDirectory(const std::string& dir) : dir_(dir) {
        std::error_code ec;
        if (fs::exists(dir_, ec)) {
            if (!fs::is_directory(dir_, ec))
                throw SettingsError(fmt::format("--out {}: exists and is not a directory", dir_));
        } else {
            fs::create_directories(dir_, ec);
            if (ec)
                throw SettingsError(
                    fmt::format("--out {}: cannot create the directory ({})", dir_, ec.message()));
            created_ = true;
        }
        try {
            AtomicFile probe((fs::path(dir_) / "clustering_study.md").string());
        } catch (const IoError&) {
            RemoveIfCreated();
            throw SettingsError(fmt::format("--out {}: the directory is not writable", dir_));
        }
    }
    ~OutputDirectory() {
        if (!kept_) RemoveIfCreated();
    }
    OutputDirectory(const OutputDirectory&) = delete;
    OutputDirectory& operator=(const OutputDirectory&) = delete;
    void Keep() { kept_ = true; }
    std::string File(const std::string& name) const { return (fs::path(dir_) / name).string(); }

  private:
    void RemoveIfCreated() noexcept {
        std::error_code ec;
        if (created_) fs::remove(dir_, ec);  // only if still empty
    }
    std::string dir_;
    bool created_ = false, kept_ = false;
};

int RunClusteringStudy(const StudyOptions& opt) {
    InstallStderrLog(opt.quiet, false);
    TerminalProgress progress(opt.quiet);
    const ThreadLimit threads(opt.threads);

    // All input is checked before any solve, and before the output directory is touched.
    const std::vector<double> eps = ParseEpsList(opt.eps);
    if (opt.threads < 0) throw SettingsError("--threads must be non-negative");
    if (!opt.references.empty() && opt.references.size() != opt.scenes.size())
        throw SettingsError(fmt::format(
            "--reference: give one per scene, in the order of the scenes ({} scene{}, {} "
            "reference{})",
            opt.scenes.size(), opt.scenes.size() == 1 ? "" : "s", opt.references.size(),
            opt.references.size() == 1 ? "" : "s"));
    std::vector<SceneStudy> studies;
    for (std::size_t i = 0; i < opt.scenes.size(); ++i) {
        SceneStudy st;
        st.spec = opt.scenes[i];
        st.scene = LoadSceneVerbose(st.spec);
        if (st.scene.flatland)
            throw SettingsError(st.scene.source +
                                " is a flatland scene (segments); the clustering study needs "
                                "polygons");
        if (st.scene.surfaces.empty()) throw SettingsError(st.scene.source + " has no surfaces");
        const SceneStats stats = st.scene.Stats();
        if (stats.emitters == 0)
            Log::Warning("{}: the scene has no emitters; every radiance is zero", st.scene.source);
        if (!json::parse(st.scene.solver_settings_json).empty())
            Log::Warning(
                "{}: the scene's \"solver\" block is ignored (the study uses the solve "
                "defaults)",
                st.scene.source);
        st.fine_reference = opt.references.empty() || opt.references[i] == "auto";
        if (!st.fine_reference) st.reference = ReadReference(opt.references[i], st.scene);
        studies.push_back(std::move(st));
    }
    OutputDirectory out(opt.out);

    std::size_t run_count = 0;
    for (SceneStudy& st : studies) {
        Log::Info("scene    {}: {} surfaces", st.scene.source, st.scene.surfaces.size());
        if (st.fine_reference) ComputeFineReference(st, eps.back(), opt.max_unclustered, &progress);
        for (double e : eps)
            for (const char* mode : kModes) {
                st.rows.push_back(StudyRun(st, e, mode, opt.max_unclustered, &progress));
                run_count += !st.rows.back().skipped;
            }
    }

    // Everything is rendered in memory first, then written.
    const std::string md = StudyMarkdown(studies, eps, opt.max_unclustered);
    const std::string js = StudyJson(studies, eps, opt).dump(2) + "\n";
    const Image error_plot = RenderPlot(ErrorVsTimePlot(studies));
    const Image links_plot = RenderPlot(LinksPlot(studies, eps));
    const std::string links_name = studies.size() == 1 ? "links_vs_eps.png" : "links_vs_k.png";
    WriteFileAtomic(out.File("clustering_study.md"), md);
    WriteFileAtomic(out.File("clustering_study.json"), js);
    WritePngPreview(out.File("error_vs_time.png"), error_plot);
    WritePngPreview(out.File(links_name), links_plot);
    out.Keep();

    if (!opt.quiet) {
        std::fputs(md.c_str(), stdout);
        std::fprintf(stderr,
                     "wrote %s: clustering_study.md, clustering_study.json, "
                     "error_vs_time.png, %s (%zu runs)\n",
                     opt.out.c_str(), links_name.c_str(), run_count);
    }
    return 0;
}

}  // namespace

void RegisterStudy(CLI::App& app, CommandRegistry& registry) {
    CLI::App* study = app.add_subcommand(
        "study",
        "Measurement studies: sweeps of one method against a reference, with tables "
        "and plots");
    study->require_subcommand(1);

    auto opt = std::make_shared<StudyOptions>();
    CLI::App* sub = study->add_subcommand(
        "clustering",
        "Clustered vs unclustered solves: links, time, memory and per-surface error against a "
        "reference, for every scene and ε");
    sub->add_option("scenes", opt->scenes,
                    "Scenes (any file `wavelux solve` loads, or builtin:NAME)")
        ->required();
    sub->add_option("--eps", opt->eps,
                    "Comma-separated oracle thresholds ε (relative to the brightest emitter)")
        ->capture_default_str();
    sub->add_option("--reference", opt->references,
                    "Reference per scene, in scene order: a `wavelux solve --report` JSON "
                    "(per-surface radiance), an EXR image of the scene camera, or auto (the "
                    "default: a fine solve at min(ε)/4, unclustered when k ≤ --max-unclustered, "
                    "else oriented); repeat the option for several scenes")
        ->allow_extra_args(false);
    sub->add_option("--out", opt->out,
                    "Output directory (created): clustering_study.md/.json, error_vs_time.png, "
                    "links_vs_k.png (links_vs_eps.png for one scene)")
        ->capture_default_str();
    sub->add_option("--max-unclustered", opt->max_unclustered,
                    "Run unclustered solves only for scenes of at most this many surfaces")
        ->capture_default_str();
    sub->add_option("--threads", opt->threads, "Worker threads (0: all cores)")
        ->capture_default_str();
    sub->add_flag("--quiet,-q", opt->quiet, "No progress, table or informational output");
    registry.Add(sub, [opt]() { return RunClusteringStudy(*opt); });
}

}  // namespace wavelux::tools
