// The outputs of the clustering study, rendered in memory before anything is written: the
// Markdown report (the settings, what the columns mean, a table per scene), all numbers as JSON
// (null for a number that is not finite) and two log-log plots.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "output_files.h"
#include "pipeline/report.h"
#include "study/study.h"

namespace wavelux::tools::study {
namespace {

using nlohmann::json;

// A fraction as a percentage to three significant digits; "–" when it is not finite.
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

// One scene's section: its reference, what was skipped or not compared, and its runs.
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

std::vector<PlotLegendEntry> ModeLegend(bool with_markers) {
    std::vector<PlotLegendEntry> legend;
    for (std::size_t m = 0; m < std::size(kModes); ++m)
        legend.push_back({kModes[m], PlotPaletteColor(m),
                          with_markers ? PlotPaletteMarker(m) : PlotMarker::None, true});
    return legend;
}

}  // namespace

std::string PairCount(std::size_t k) {
    const std::string s = fmt::format("{:.1e}", double(k) * double(k));
    const auto e = s.find('e');
    std::string exp = s.substr(e + 1);
    const bool neg = exp[0] == '-';
    exp.erase(0, exp.find_first_not_of("+-0"));
    return s.substr(0, e) + "e" + (neg ? "-" : "") + (exp.empty() ? "0" : exp);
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
        eps_list, ToString(d.basis), ToString(ResolveOracle(d)), ToString(d.norm),
        ToString(d.solver), d.min_area, d.visibility_rays, d.multigrid,
        ToString(d.cluster_visibility));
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
               std::size_t max_unclustered, int threads) {
    json j;
    j["wavelux_version"] = "0.1.0";
    j["study"] = "clustering";
    j["eps"] = eps;
    j["modes"] = std::vector<std::string>(std::begin(kModes), std::end(kModes));
    j["max_unclustered"] = max_unclustered;
    j["threads"] = threads;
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
            o["residual"] = JsonNumber(row.residual);
            if (ref.per_surface())
                o["error"] = {{"kind", "surfaces"},
                              {"rms", JsonNumber(row.errors.rms)},
                              {"max", JsonNumber(row.errors.max)},
                              {"area_weighted_mean", JsonNumber(row.errors.area_mean)},
                              {"surfaces_compared", row.errors.compared},
                              {"surfaces_skipped", row.errors.skipped}};
            else
                o["error"] = {{"kind", "image"},
                              {"relative_rmse", JsonNumber(row.errors.rms)},
                              {"mean_abs_relative_error", JsonNumber(row.errors.area_mean)},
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

// Per-surface (or image) RMS error against total seconds: the polylines follow ε from coarse
// to fine.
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

// Over the scenes by k; for a single scene over ε.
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

}  // namespace wavelux::tools::study
