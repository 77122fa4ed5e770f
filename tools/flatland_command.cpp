// `wavelux flatland …`: the flatland experiments of the seed chapter §3 on two unit segments
// (lib/flatland/operator_matrix.h), and flatland radiosity of segment scenes.
//   flatland matrix     the coupling matrix as a dot picture (seed Figures 2–4)
//   flatland sparsity   entries kept above ε and the thresholded mat-vec error against n
//   flatland solve      a JSON segment scene through the same refiner and solver as `solve`
// Each subcommand has its own Register… function below; RegisterFlatland adds them to the
// `flatland` group.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "basis/two_scale.h"
#include "commands.h"
#include "flatland/operator_matrix.h"
#include "io/png.h"
#include "output_files.h"
#include "pipeline/report.h"
#include "pipeline/solve_run.h"
#include "setting_flags.h"
#include "terminal.h"
#include "util/error.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/stats.h"
#include "util/timer.h"

namespace wavelux::tools {
namespace {

using flatland::Realization;

// Largest nodal size N = n·M the commands accept: sparsity stores N² floats (1 GiB at 16384),
// the picture draws N² dots.
constexpr int kMaxSparsitySize = 16384;
constexpr int kMaxPictureSize = 2048;

// ---- flatland matrix ------------------------------------------------------------------------

// The matrix as black dots on white, one square cell per entry, rows top to bottom, dot radius
// half a cell at the largest |a_ij| and, with decades == 0, proportional to |a_ij| / max|a|;
// with decades > 0 logarithmic instead: radius ∝ 1 + log10(|a_ij| / max) / decades, so entries
// `decades` orders of magnitude below the largest vanish. Anti-aliased by 4×4 supersampling.
// Wavelet realizations get light grey lines at the level boundaries.
std::vector<std::uint8_t> DrawMatrix(const std::vector<double>& a, int size, int m, int n,
                                     bool levels, int cell, double decades, int& width) {
    const int margin = 4;
    width = size * cell + 2 * margin;
    std::vector<std::uint8_t> rgb(std::size_t(width) * width * 3, 255);
    double max_abs = 0;
    for (double v : a) max_abs = std::max(max_abs, std::abs(v));
    auto shade = [&](int x, int y, double coverage, int grey) {
        const std::size_t p = (std::size_t(y) * width + x) * 3;
        for (int c = 0; c < 3; ++c) {
            const double v = rgb[p + c] * (1 - coverage) + grey * coverage;
            rgb[p + c] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
        }
    };
    auto radius = [&](double v) {
        const double rel = std::abs(v) / max_abs;
        if (decades <= 0) return 0.5 * cell * rel;
        return rel > 0 ? 0.5 * cell * std::max(0.0, 1 + std::log10(rel) / decades) : 0.0;
    };
    if (levels) {
        // Boundaries between the coarse block and the wavelet levels: 2^l blocks of M.
        for (int b = 1; b < n; b *= 2) {
            const int pos = margin + b * m * cell;
            for (int t = margin; t < width - margin; ++t) {
                shade(pos, t, 1.0, 200);
                shade(t, pos, 1.0, 200);
            }
        }
    }
    if (max_abs <= 0) return rgb;
    constexpr int kSub = 4;
    for (int i = 0; i < size; ++i)
        for (int j = 0; j < size; ++j) {
            const double r = radius(a[std::size_t(i) * size + j]);
            if (r <= 0) continue;
            const double cx = margin + (j + 0.5) * cell, cy = margin + (i + 0.5) * cell;
            const int x0 = static_cast<int>(std::floor(cx - r)),
                      x1 = static_cast<int>(std::ceil(cx + r));
            const int y0 = static_cast<int>(std::floor(cy - r)),
                      y1 = static_cast<int>(std::ceil(cy + r));
            for (int y = std::max(y0, 0); y < std::min(y1 + 1, width); ++y)
                for (int x = std::max(x0, 0); x < std::min(x1 + 1, width); ++x) {
                    int inside = 0;
                    for (int sy = 0; sy < kSub; ++sy)
                        for (int sx = 0; sx < kSub; ++sx) {
                            const double px = x + (sx + 0.5) / kSub - cx;
                            const double py = y + (sy + 0.5) / kSub - cy;
                            if (px * px + py * py <= r * r) ++inside;
                        }
                    if (inside > 0) shade(x, y, double(inside) / (kSub * kSub), 0);
                }
        }
    return rgb;
}

void RegisterMatrix(CLI::App& group, CommandRegistry& registry) {
    struct Options {
        std::string config = "parallel", basis = "haar", realization = "nodal", out;
        int n = 32;
        int cell = 0;
        std::string scale = "linear";
        double decades = 4;
        bool quiet = false;
    };
    auto opt = std::make_shared<Options>();
    CLI::App* sub = group.add_subcommand(
        "matrix",
        "Draw the coupling matrix of two segments (dot size ~ |G_ij|), as in the seed's "
        "Figures 2-4");
    sub->add_option("--config", opt->config, "parallel or perpendicular")->capture_default_str();
    sub->add_option("--n", opt->n, "elements per segment (a power of two >= 2)")
        ->capture_default_str();
    sub->add_option("--basis", opt->basis, "haar, f2, m2 or m3")->capture_default_str();
    sub->add_option("--realization", opt->realization, "nodal, standard or nonstandard")
        ->capture_default_str();
    sub->add_option("--cell", opt->cell, "pixels per matrix entry (0: about 768 pixels wide)");
    sub->add_option("--scale", opt->scale,
                    "dot radius: linear (proportional to |G_ij| / max) or log (over --decades)")
        ->capture_default_str();
    sub->add_option("--decades", opt->decades, "orders of magnitude shown with --scale log")
        ->capture_default_str();
    sub->add_option("--out", opt->out, "output PNG")->required();
    sub->add_flag("--quiet,-q", opt->quiet, "no informational output");
    registry.Add(sub, [opt]() {
        InstallStderrLog(opt->quiet, false);
        const flatland::Configuration config = flatland::ParseConfiguration(opt->config);
        const Realization realization = flatland::ParseRealization(opt->realization);
        const TwoScaleFilters& filters = FiltersFor(opt->basis);
        flatland::CheckElementCount(opt->n, "--n");
        const int size = opt->n * filters.m;
        if (size > kMaxPictureSize)
            throw SettingsError(fmt::format(
                "--n {} with basis {} gives a {}x{} matrix; at most {} functions per segment "
                "can be drawn",
                opt->n, opt->basis, size, size, kMaxPictureSize));
        if (opt->cell < 0 || opt->cell > 64) throw SettingsError("--cell must lie in 0..64");
        if (opt->scale != "linear" && opt->scale != "log")
            throw SettingsError("--scale must be linear or log (got '" + opt->scale + "')");
        if (!(opt->decades > 0 && opt->decades <= 16))
            throw SettingsError("--decades must lie in (0, 16]");
        CheckOutputFile(opt->out, ".png", "--out must name a .png file");

        TerminalProgress progress(opt->quiet);
        const std::vector<double> a = flatland::PyramidLayout(
            flatland::RealizedMatrix(config, opt->basis, opt->n, realization, &progress),
            opt->basis, opt->n, realization);
        const int cell = opt->cell > 0 ? opt->cell : std::max(1, 768 / size);
        int width = 0;
        const std::vector<std::uint8_t> rgb =
            DrawMatrix(a, size, filters.m, opt->n, realization != Realization::kNodal, cell,
                       opt->scale == "log" ? opt->decades : 0.0, width);
        WritePng8(opt->out, width, width, rgb);
        if (!opt->quiet) {
            double max_abs = 0;
            for (double v : a) max_abs = std::max(max_abs, std::abs(v));
            std::printf("wrote %s: %s, %s, n = %d (%dx%d), %s, %s dots; max |G| = %.6g\n",
                        opt->out.c_str(), flatland::Name(config), opt->basis.c_str(), opt->n, size,
                        size, flatland::Name(realization), opt->scale.c_str(), max_abs);
        }
        return 0;
    });
}

// ---- flatland sparsity ----------------------------------------------------------------------

void RegisterSparsity(CLI::App& group, CommandRegistry& registry) {
    struct Options {
        std::string config = "parallel", basis = "haar", json_out;
        std::vector<double> eps = {1e-2, 1e-3, 1e-4};
        int min_n = 32, max_n = 4096, threads = 0;
        bool quiet = false;
    };
    auto opt = std::make_shared<Options>();
    CLI::App* sub = group.add_subcommand(
        "sparsity",
        "Entries above eps (relative to the largest) in the nodal, standard and non-standard "
        "realizations for n = 32 ... max-n, with the thresholded mat-vec error and growth "
        "exponents");
    sub->add_option("--config", opt->config, "parallel or perpendicular")->capture_default_str();
    sub->add_option("--basis", opt->basis, "haar, f2, m2 or m3")->capture_default_str();
    sub->add_option("--eps", opt->eps, "relative thresholds, comma separated")
        ->delimiter(',')
        ->capture_default_str();
    sub->add_option("--min-n", opt->min_n, "smallest n")->capture_default_str();
    sub->add_option("--max-n", opt->max_n, "largest n (a power of two)")->capture_default_str();
    sub->add_option("--json", opt->json_out, "write the results as JSON");
    sub->add_option("--threads", opt->threads, "worker threads (0: all cores)");
    sub->add_flag("--quiet,-q", opt->quiet, "no progress bars");
    registry.Add(sub, [opt]() {
        InstallStderrLog(opt->quiet, false);
        const flatland::Configuration config = flatland::ParseConfiguration(opt->config);
        const TwoScaleFilters& filters = FiltersFor(opt->basis);
        flatland::CheckElementCount(opt->min_n, "--min-n");
        flatland::CheckElementCount(opt->max_n, "--max-n");
        if (opt->max_n < opt->min_n)
            throw SettingsError(
                fmt::format("--max-n {} is smaller than --min-n {}", opt->max_n, opt->min_n));
        if (std::int64_t(opt->max_n) * filters.m > kMaxSparsitySize)
            throw SettingsError(fmt::format(
                "--max-n {} with basis {} gives {} functions per segment; at most {} fit the "
                "float matrix (N^2 * 4 bytes)",
                opt->max_n, opt->basis, std::int64_t(opt->max_n) * filters.m, kMaxSparsitySize));
        if (opt->eps.empty()) throw SettingsError("--eps needs at least one value");
        for (double e : opt->eps)
            if (!(e > 0 && e < 1))
                throw SettingsError(fmt::format("--eps values must lie in (0, 1) (got {})", e));
        std::sort(opt->eps.begin(), opt->eps.end(), std::greater<>());
        if (opt->threads < 0) throw SettingsError("--threads must be >= 0");
        CheckOutputDirectory(opt->json_out);
        const ThreadLimit limit(opt->threads);
        TerminalProgress progress(opt->quiet);

        std::printf(
            "flatland sparsity: %s segments, basis %s (M = %d per element; N = n*M functions "
            "per segment)\n",
            flatland::Name(config), opt->basis.c_str(), filters.m);
        std::printf(
            "kept: entries with |G| > eps * max|G| of the realization; err: "
            "||(G - G_eps) x|| / ||G x||,\n"
            "x = projection of f(t) = 1 + 4 exp(-((t - 0.3)/0.1)^2), products in the "
            "realization, norms in L2\n\n");
        std::printf("%6s %6s %10s %7s | %10s %9s | %10s %9s | %10s %9s\n", "n", "N", "N^2", "eps",
                    "nodal", "err", "standard", "err", "non-std", "err");
        std::vector<flatland::SparsityRow> rows;
        for (int n = opt->min_n; n <= opt->max_n; n *= 2) {
            rows.push_back(flatland::MeasureSparsity(config, opt->basis, n, opt->eps, &progress));
            const flatland::SparsityRow& row = rows.back();
            for (std::size_t k = 0; k < opt->eps.size(); ++k) {
                std::printf("%6d %6d %10llu %7.0e", row.n, row.size,
                            static_cast<unsigned long long>(row.entries), opt->eps[k]);
                for (const auto& r : row.realizations)
                    std::printf(" | %10llu %9.2e",
                                static_cast<unsigned long long>(r.thresholds[k].kept),
                                r.thresholds[k].matvec_error);
                std::printf("\n");
            }
            std::fflush(stdout);
        }

        // Growth exponents p of kept ~ n^p: least squares over all n, and the last octave with
        // its increment (a count growing like log n adds a constant per octave).
        std::vector<double> ns;
        for (const auto& row : rows) ns.push_back(row.n);
        auto kept_series = [&](std::size_t r, std::size_t k) {
            std::vector<double> y;
            for (const auto& row : rows)
                y.push_back(double(row.realizations[r].thresholds[k].kept));
            return y;
        };
        auto last_octave = [&](const std::vector<double>& y) {
            const std::size_t s = y.size();
            return s >= 2 && y[s - 2] > 0 && y[s - 1] > 0 ? std::log2(y[s - 1] / y[s - 2])
                                                          : std::nan("");
        };
        auto rounded = [](double p) { return std::abs(p) < 5e-3 ? 0.0 : p; };  // no "-0.00"
        std::vector<double> nlogn;
        for (double n : ns) nlogn.push_back(n * std::log2(n));
        const int before_last = rows.size() >= 2 ? rows[rows.size() - 2].n : rows.back().n;
        std::printf(
            "\ngrowth exponent p of kept ~ n^p, least squares over n = %d..%d "
            "[p over the last octave %d->%d, entries added in it]\n",
            rows.front().n, rows.back().n, before_last, rows.back().n);
        std::printf("%7s | %25s | %25s | %25s\n", "eps", "nodal", "standard", "non-std");
        nlohmann::json exponents = nlohmann::json::object();
        for (std::size_t k = 0; k < opt->eps.size(); ++k) {
            std::printf("%7.0e", opt->eps[k]);
            for (std::size_t r = 0; r < 3; ++r) {
                const std::vector<double> y = kept_series(r, k);
                const double p = rounded(flatland::GrowthExponent(ns, y));
                const double last = rounded(last_octave(y));
                const long long added =
                    y.size() >= 2 ? static_cast<long long>(y.back() - y[y.size() - 2]) : 0;
                std::printf(" | %5.2f [%5.2f, %+10lld]", p, last, added);
                auto& e = exponents[flatland::Name(flatland::kRealizations[r])];
                e.push_back({{"eps", opt->eps[k]},
                             {"exponent", p},
                             {"last_octave", JsonNumber(last)},
                             {"last_octave_added", added}});
            }
            std::printf("\n");
        }
        std::printf("for reference over the same n: n log n has p = %.2f, n has 1, n^2 has 2\n",
                    flatland::GrowthExponent(ns, nlogn));

        if (!opt->json_out.empty()) {
            nlohmann::json j;
            j["config"] = flatland::Name(config);
            j["basis"] = opt->basis;
            j["m"] = filters.m;
            j["eps"] = opt->eps;
            j["test_vector"] = "projection of f(t) = 1 + 4 exp(-((t - 0.3)/0.1)^2)";
            nlohmann::json list = nlohmann::json::array();
            for (const auto& row : rows) {
                nlohmann::json jr = {{"n", row.n},
                                     {"size", row.size},
                                     {"entries", row.entries},
                                     {"seconds", row.seconds}};
                for (const auto& r : row.realizations) {
                    nlohmann::json t = nlohmann::json::array();
                    for (const auto& c : r.thresholds)
                        t.push_back(
                            {{"eps", c.eps}, {"kept", c.kept}, {"matvec_error", c.matvec_error}});
                    jr[flatland::Name(r.realization)] = {{"max_abs", r.max_abs},
                                                         {"thresholds", std::move(t)}};
                }
                list.push_back(std::move(jr));
            }
            j["rows"] = std::move(list);
            j["exponents"] = std::move(exponents);
            j["nlogn_exponent"] = flatland::GrowthExponent(ns, nlogn);
            WriteJsonFile(opt->json_out, j);
        }
        return 0;
    });
}

// ---- flatland solve -------------------------------------------------------------------------

// Per segment: name, end points, length, material, average radiosity, and its elements.
nlohmann::json SegmentsJson(const SolveRun& run) {
    const RadiositySystem& sys = *run.system;
    const Hierarchy& h = sys.hierarchy();
    // Elements and leaves per input segment (every element node's payload is its segment).
    std::vector<std::size_t> elements(h.surface_count(), 0), leaves(h.surface_count(), 0);
    for (NodeId n = 0; n < h.size(); ++n) {
        if (!h.IsElement(n)) continue;
        ++elements[h.Surface(n)];
        leaves[h.Surface(n)] += h.node(n).IsLeaf();
    }
    nlohmann::json out = nlohmann::json::array();
    for (std::uint32_t i = 0; i < run.scene.surfaces.size(); ++i) {
        const Surface& s = run.scene.surfaces[i];
        out.push_back({{"index", i},
                       {"name", s.name.str()},
                       {"side", s.back_side ? "back" : "front"},
                       {"from", {s.shape.v[0].x, s.shape.v[0].y}},
                       {"to", {s.shape.v[1].x, s.shape.v[1].y}},
                       {"length", s.area},
                       {"material", run.scene.materials[s.material].name},
                       {"radiosity", ToJson(sys.solution().Average(i))},
                       {"elements", elements[i]},
                       {"leaf_elements", leaves[i]}});
    }
    return out;
}

void RegisterSolveFlatland(CLI::App& group, CommandRegistry& registry) {
    struct Options {
        std::string scene, report;
        SettingFlags settings;
        bool quiet = false, stats = false;
    };
    auto opt = std::make_shared<Options>();
    CLI::App* sub = group.add_subcommand(
        "solve",
        "Solve a flatland scene (JSON segments with \"flatland\": true) by hierarchical or "
        "wavelet radiosity with the same refiner and solver as `wavelux solve`");
    sub->add_option("scene", opt->scene, "JSON flatland scene")->required();
    opt->settings.Add(*sub,
                      {"basis", "oracle", "norm", "eps", "min_area", "solver", "tolerance",
                       "max_iterations", "visibility_rays", "multigrid", "seed", "threads"},
                      {{"min_area", "--min-length"}});
    sub->add_option("--report", opt->report,
                    "JSON report: per-segment average radiosity, elements, links, time per phase");
    sub->add_flag("--quiet,-q", opt->quiet, "No progress or informational output");
    sub->add_flag("--stats", opt->stats, "Print named counters at the end");
    registry.Add(sub, [opt]() {
        const Options& o = *opt;
        InstallStderrLog(o.quiet, false);
        const SolveSettings flags = o.settings.Resolve(nullptr);
        CheckOutputDirectory(o.report);
        const ThreadLimit threads(int(flags.threads));
        stats::ResetAll();
        Timer total, load;
        Scene scene = LoadSceneLogged(o.scene);
        if (!scene.flatland)
            throw SettingsError(o.scene +
                                " is not a flatland scene (give \"flatland\": true and "
                                "\"segments\"); use `wavelux solve` for 3D scenes");
        const double load_seconds = load.Seconds();
        const SolveSettings settings = o.settings.Resolve(&scene);
        TerminalProgress progress(o.quiet);
        SolveRun run = RunSolve(std::move(scene), settings, &progress);
        run.times["load"] = load_seconds;
        run.times["total"] = total.Seconds();
        const RadiositySystem& sys = *run.system;
        if (!o.report.empty()) {
            nlohmann::json j;
            j["wavelux_version"] = "0.1.0";
            j["scene"] = run.scene.source;
            j["flatland"] = true;
            j["settings"] = SettingsJson(run.settings);
            j["elements"] = sys.hierarchy().size();
            std::size_t leaves = 0;
            for (NodeId n = 0; n < sys.hierarchy().size(); ++n)
                leaves += sys.hierarchy().node(n).IsLeaf();
            j["leaf_elements"] = leaves;
            j["links"] = sys.links().size();
            j["iterations"] = run.result.total_iterations;
            j["residual"] = run.result.last.residual;
            j["converged"] = run.result.converged;
            j["refinement_passes"] = RefinementPassesJson(run.result);
            j["times"] = run.times;
            j["counters"] = CountersJson();
            j["segments"] = SegmentsJson(run);
            WriteJsonFile(o.report, j);
        }
        if (!o.quiet) {
            std::printf(
                "flatland solve %s: basis %s, oracle %s, eps %g: %zu elements, %zu links, "
                "%d iterations%s, %.3f s\n",
                run.scene.source.c_str(), ToString(run.settings.basis), ToString(run.oracle),
                run.settings.eps, sys.hierarchy().size(), sys.links().size(),
                run.result.total_iterations, run.result.converged ? "" : " (not converged)",
                run.times["total"]);
            std::printf("%5s %-16s %10s %12s %12s %12s\n", "index", "segment", "length", "B.r",
                        "B.g", "B.b");
            for (std::uint32_t i = 0; i < run.scene.surfaces.size(); ++i) {
                const Surface& s = run.scene.surfaces[i];
                const Rgb b = sys.solution().Average(i);
                std::printf("%5u %-16s %10.4g %12.6g %12.6g %12.6g\n", i, s.name.c_str(), s.area,
                            b.r, b.g, b.b);
            }
            if (!o.report.empty()) std::printf("wrote %s\n", o.report.c_str());
        }
        if (opt->stats) {
            for (const auto& [name, value] : stats::Snapshot())
                std::printf("%s = %lld\n", name.c_str(), static_cast<long long>(value));
        }
        return 0;
    });
}

}  // namespace

void RegisterFlatland(CLI::App& app, CommandRegistry& registry) {
    CLI::App* group = app.add_subcommand(
        "flatland",
        "Flatland: coupling matrices of two segments (seed chapter §3) and radiosity of segment "
        "scenes");
    group->require_subcommand(1);
    RegisterMatrix(*group, registry);
    RegisterSparsity(*group, registry);
    RegisterSolveFlatland(*group, registry);
    // Further subcommands register here with their own Register… function.
}

}  // namespace wavelux::tools
