// `wavelux compare A.exr B.exr`: per-pixel error of image A against the reference image B
// (RMSE, relative RMSE, mean absolute relative error, max error, optionally a heatmap), and
// `wavelux compare --reports A.json B.json`: per-surface radiance differences of two
// `wavelux solve --report` files (B is the reference).

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "io/exr.h"
#include "io/png.h"
#include "metrics/image_metrics.h"
#include "output_files.h"
#include "report_reader.h"
#include "terminal.h"
#include "util/error.h"
#include "util/log.h"

namespace wavelux::tools {
namespace {

using nlohmann::json;

struct CompareOptions {
    std::vector<std::string> files;  // test, reference
    bool reports = false;
    std::string mask, json_out, heatmap, layer;
    double floor = kDefaultRelativeFloor;
    double heatmap_scale = 0;
    int limit = 40;
    bool quiet = false;
};

json ErrorsJson(const ChannelErrors& e) {
    return {{"rmse", JsonNumber(e.rmse)},
            {"relative_rmse", JsonNumber(e.relative_rmse)},
            {"mean_abs_relative_error", JsonNumber(e.mean_abs_relative_error)},
            {"max_abs_error", JsonNumber(e.max_abs_error)},
            {"reference_mean", JsonNumber(e.reference_mean)}};
}

// ---- images ---------------------------------------------------------------------------------

std::vector<std::uint8_t> ReadMask(const std::string& path, int width, int height) {
    int w = 0, h = 0;
    const std::vector<std::uint8_t> rgb = ReadPng8(path, w, h);
    if (w != width || h != height)
        throw SettingsError(
            fmt::format("mask {} is {}x{} but the images are {}x{}", path, w, h, width, height));
    std::vector<std::uint8_t> mask(std::size_t(w) * std::size_t(h), 0);
    for (std::size_t i = 0; i < mask.size(); ++i)
        mask[i] = (rgb[3 * i] | rgb[3 * i + 1] | rgb[3 * i + 2]) != 0 ? 1 : 0;
    return mask;
}

bool IsPng(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".png";
}

// An OpenEXR image (linear radiance), or a PNG's display values (its 8-bit codes / 255, after
// the tone curve and sRGB encoding): PNGs compare pictures as shown, e.g. a browser's
// screenshot against the program's preview.
Image ReadComparable(const std::string& path, const std::string& layer) {
    if (!IsPng(path)) return ReadExr(path, layer);
    if (!layer.empty()) throw SettingsError("--layer applies to OpenEXR files, not " + path);
    int w = 0, h = 0;
    const std::vector<std::uint8_t> rgb = ReadPng8(path, w, h);
    Image image(w, h);
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
        image.pixels[i] =
            Rgb(rgb[3 * i] / 255.0f, rgb[3 * i + 1] / 255.0f, rgb[3 * i + 2] / 255.0f);
    return image;
}

int CompareImageFiles(const CompareOptions& opt) {
    const std::string& test_path = opt.files[0];
    const std::string& ref_path = opt.files[1];
    if (IsPng(test_path) != IsPng(ref_path))
        throw SettingsError("compare two OpenEXR images or two PNG images, not one of each: " +
                            test_path + ", " + ref_path);
    const Image test = ReadComparable(test_path, opt.layer);
    const Image reference = ReadComparable(ref_path, opt.layer);
    if (test.width != reference.width || test.height != reference.height)
        throw SettingsError(fmt::format("image sizes differ: {} is {}x{}, {} is {}x{}", test_path,
                                        test.width, test.height, ref_path, reference.width,
                                        reference.height));
    std::vector<std::uint8_t> mask;
    if (!opt.mask.empty()) mask = ReadMask(opt.mask, test.width, test.height);
    const std::vector<std::uint8_t>* mask_ptr = opt.mask.empty() ? nullptr : &mask;

    const ImageComparison cmp = CompareImages(test, reference, mask_ptr, opt.floor);

    // A path-traced reference carries its own noise; its RMS standard error is the level below
    // which differences cannot be resolved.
    double noise_rms = -1;
    if (opt.layer.empty() && !IsPng(ref_path)) {
        const auto layers = ListExrLayers(ref_path);
        if (std::find(layers.begin(), layers.end(), "stderr") != layers.end()) {
            const Image se = ReadExr(ref_path, "stderr");
            if (se.width == reference.width && se.height == reference.height) {
                double sum = 0;
                std::size_t n = 0;
                for (std::size_t i = 0; i < se.pixels.size(); ++i) {
                    if (mask_ptr && !mask[i]) continue;
                    if (!se.pixels[i].IsFinite()) continue;
                    for (int c = 0; c < 3; ++c) sum += double(se.pixels[i][c]) * se.pixels[i][c];
                    n += 3;
                }
                if (n > 0) noise_rms = std::sqrt(sum / double(n));
            }
        }
    }

    double scale = opt.heatmap_scale;
    if (!opt.heatmap.empty()) {
        int w = 0, h = 0;
        const std::vector<std::uint8_t> rgb =
            ErrorHeatmap(test, reference, w, h, &scale, mask_ptr, opt.floor);
        WritePng8(opt.heatmap, w, h, rgb);
    }

    if (!opt.quiet) {
        std::printf("test       %s\n", test_path.c_str());
        std::printf("reference  %s\n", ref_path.c_str());
        std::printf("pixels     %zu compared (%dx%d", cmp.pixels, test.width, test.height);
        if (mask_ptr) std::printf(", mask %s", opt.mask.c_str());
        std::printf(")\n");
        if (cmp.nonfinite_pixels > 0)
            std::printf("skipped    %zu pixels with NaN or infinite values\n",
                        cmp.nonfinite_pixels);
        std::printf("\n%-8s %12s %12s %12s %12s %12s\n", "channel", "ref mean", "RMSE", "rel RMSE",
                    "MARE", "max error");
        const char* names[] = {"R", "G", "B"};
        auto row = [](const char* name, const ChannelErrors& e) {
            std::printf("%-8s %12.5g %12.5g %12.5g %12.5g %12.5g\n", name, e.reference_mean, e.rmse,
                        e.relative_rmse, e.mean_abs_relative_error, e.max_abs_error);
        };
        for (int c = 0; c < 3; ++c) row(names[c], cmp.channels[std::size_t(c)]);
        row("all", cmp.overall);
        std::printf("\nMARE floor %.4g (%.3g x reference mean)\n", cmp.floor, opt.floor);
        if (noise_rms >= 0)
            std::printf(
                "reference noise: RMS standard error %.5g (%.3g of the mean)\n", noise_rms,
                cmp.overall.reference_mean > 0 ? noise_rms / cmp.overall.reference_mean : 0.0);
        if (!opt.heatmap.empty())
            std::printf(
                "heatmap    %s: relative error, full scale %.4g (ticks at 0, 25, 50, 75, "
                "100%%)\n",
                opt.heatmap.c_str(), scale);
    }

    if (!opt.json_out.empty()) {
        json j;
        j["test"] = test_path;
        j["reference"] = ref_path;
        j["layer"] = opt.layer;
        j["width"] = test.width;
        j["height"] = test.height;
        j["mask"] = opt.mask;
        j["pixels"] = cmp.pixels;
        j["nonfinite_pixels"] = cmp.nonfinite_pixels;
        j["floor"] = cmp.floor;
        j["channels"] = {{"R", ErrorsJson(cmp.channels[0])},
                         {"G", ErrorsJson(cmp.channels[1])},
                         {"B", ErrorsJson(cmp.channels[2])}};
        j["overall"] = ErrorsJson(cmp.overall);
        if (noise_rms >= 0) j["reference_stderr_rms"] = noise_rms;
        if (!opt.heatmap.empty()) j["heatmap"] = {{"file", opt.heatmap}, {"scale", scale}};
        WriteJsonFile(opt.json_out, j);
    }
    return 0;
}

// ---- reports --------------------------------------------------------------------------------

struct SurfaceEntry {
    std::uint64_t index = 0;
    std::string name, side;
    double area = 0;
    std::array<double, 3> radiance{};
};

std::vector<SurfaceEntry> ReadReportSurfaces(const std::string& path) {
    const json j = ReadJsonFile(path);
    const json& surfaces = ReportSurfaces(j, path);
    std::vector<SurfaceEntry> out;
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
        const json& s = surfaces[k];
        const std::string at = fmt::format("/surfaces/{}", k);
        auto fail = [&](const std::string& key, const std::string& what) {
            throw SceneError({path, 0, key.empty() ? at : at + "/" + key}, what);
        };
        if (!s.is_object()) fail("", "expected an object");
        SurfaceEntry e;
        e.index = ReportSurfaceIndex(s, path, k);
        if (!s.contains("name") || !s["name"].is_string()) fail("name", "expected a string");
        e.name = s["name"].get<std::string>();
        if (!s.contains("side") || !s["side"].is_string()) fail("side", "expected a string");
        e.side = s["side"].get<std::string>();
        if (!s.contains("area") || !s["area"].is_number()) fail("area", "expected a number");
        e.area = s["area"].get<double>();
        if (!std::isfinite(e.area) || e.area < 0) fail("area", "expected a finite area >= 0");
        e.radiance = ReportSurfaceRadiance(s, path, k);
        out.push_back(std::move(e));
    }
    return out;
}

int CompareReports(const CompareOptions& opt) {
    const std::string& test_path = opt.files[0];
    const std::string& ref_path = opt.files[1];
    const std::vector<SurfaceEntry> test = ReadReportSurfaces(test_path);
    const std::vector<SurfaceEntry> ref = ReadReportSurfaces(ref_path);

    std::map<std::uint64_t, std::size_t> test_by_index;
    for (std::size_t k = 0; k < test.size(); ++k) {
        if (!test_by_index.emplace(test[k].index, k).second)
            throw SceneError({test_path, 0, fmt::format("/surfaces/{}/index", k)},
                             fmt::format("surface index {} appears twice", test[k].index));
    }
    if (test.size() != ref.size())
        throw SceneError({test_path, 0, "/surfaces"},
                         fmt::format("{} surfaces, but the reference {} has {}: the reports are "
                                     "from different scenes",
                                     test.size(), ref_path, ref.size()));

    struct Row {
        const SurfaceEntry* t;
        const SurfaceEntry* r;
        double abs[3], rel[3];
        double max_abs = 0, max_rel = 0;
    };
    std::vector<Row> rows;
    double area_sum = 0, weighted_ref = 0;
    for (const SurfaceEntry& r : ref) {
        area_sum += r.area;
        weighted_ref += r.area * (r.radiance[0] + r.radiance[1] + r.radiance[2]) / 3.0;
    }
    const double mean_ref = area_sum > 0 ? weighted_ref / area_sum : 0.0;
    const double floor = std::max(opt.floor * std::abs(mean_ref), 1e-30);

    std::map<std::uint64_t, bool> seen;
    for (std::size_t k = 0; k < ref.size(); ++k) {
        const SurfaceEntry& r = ref[k];
        if (!seen.emplace(r.index, true).second)
            throw SceneError({ref_path, 0, fmt::format("/surfaces/{}/index", k)},
                             fmt::format("surface index {} appears twice", r.index));
        const auto it = test_by_index.find(r.index);
        if (it == test_by_index.end())
            throw SceneError(
                {test_path, 0, "/surfaces"},
                fmt::format("no surface with index {} (in the reference: '{}')", r.index, r.name));
        const SurfaceEntry& t = test[it->second];
        if (t.name != r.name || t.side != r.side)
            throw SceneError({test_path, 0, fmt::format("/surfaces/{}", it->second)},
                             fmt::format("surface {} is '{}' ({}) but '{}' ({}) in the reference "
                                         "{}: the reports are from different scenes",
                                         r.index, t.name, t.side, r.name, r.side, ref_path));
        Row row{&t, &r, {}, {}};
        for (int c = 0; c < 3; ++c) {
            row.abs[c] = t.radiance[c] - r.radiance[c];
            row.rel[c] = row.abs[c] / std::max(std::abs(r.radiance[c]), floor);
            row.max_abs = std::max(row.max_abs, std::abs(row.abs[c]));
            row.max_rel = std::max(row.max_rel, std::abs(row.rel[c]));
        }
        rows.push_back(row);
    }
    std::sort(rows.begin(), rows.end(),
              [](const Row& a, const Row& b) { return a.r->index < b.r->index; });

    // Area-weighted RMS over surfaces and channels, relative and absolute.
    double sum_rel2 = 0, sum_abs2 = 0;
    const Row* worst = nullptr;
    for (const Row& row : rows) {
        for (int c = 0; c < 3; ++c) {
            sum_rel2 += row.r->area * row.rel[c] * row.rel[c];
            sum_abs2 += row.r->area * row.abs[c] * row.abs[c];
        }
        if (!worst || row.max_rel > worst->max_rel) worst = &row;
    }
    const double rms_rel = area_sum > 0 ? std::sqrt(sum_rel2 / (3.0 * area_sum)) : 0.0;
    const double rms_abs = area_sum > 0 ? std::sqrt(sum_abs2 / (3.0 * area_sum)) : 0.0;

    if (!opt.quiet) {
        std::printf("test       %s\n", test_path.c_str());
        std::printf("reference  %s\n", ref_path.c_str());
        std::printf("surfaces   %zu\n\n", rows.size());
        std::vector<const Row*> shown;
        for (const Row& row : rows) shown.push_back(&row);
        const bool truncated = opt.limit >= 0 && shown.size() > std::size_t(opt.limit);
        if (truncated) {
            std::stable_sort(shown.begin(), shown.end(),
                             [](const Row* a, const Row* b) { return a->max_rel > b->max_rel; });
            shown.resize(std::size_t(opt.limit));
            std::printf("the %d surfaces with the largest relative difference:\n", opt.limit);
        }
        std::printf("%6s  %-20s %-5s %11s %11s %11s %11s %9s\n", "index", "name", "side", "area",
                    "L ref", "L test", "max |dL|", "max rel");
        for (const Row* row : shown) {
            const SurfaceEntry& r = *row->r;
            const SurfaceEntry& t = *row->t;
            const std::string name = r.name.size() > 20 ? r.name.substr(0, 19) + "~" : r.name;
            std::printf("%6llu  %-20s %-5s %11.5g %11.5g %11.5g %11.4g %8.3f%%\n",
                        static_cast<unsigned long long>(r.index), name.c_str(), r.side.c_str(),
                        r.area, (r.radiance[0] + r.radiance[1] + r.radiance[2]) / 3.0,
                        (t.radiance[0] + t.radiance[1] + t.radiance[2]) / 3.0, row->max_abs,
                        100.0 * row->max_rel);
        }
        if (truncated)
            std::printf("(%zu more surfaces; all are in --json)\n", rows.size() - shown.size());
        std::printf(
            "\nL = radiance averaged over R, G, B; differences are per channel, test - "
            "reference\n");
        std::printf("relative to max(|L ref|, %.4g)  (%.3g x area-weighted mean %.5g)\n", floor,
                    opt.floor, mean_ref);
        std::printf("area-weighted RMS relative difference  %.5g (%.3f%%)\n", rms_rel,
                    100.0 * rms_rel);
        std::printf("area-weighted RMS difference           %.5g\n", rms_abs);
        if (worst)
            std::printf("largest relative difference            %.3f%% (surface %llu '%s' %s)\n",
                        100.0 * worst->max_rel, static_cast<unsigned long long>(worst->r->index),
                        worst->r->name.c_str(), worst->r->side.c_str());
    }

    if (!opt.json_out.empty()) {
        json j;
        j["test"] = test_path;
        j["reference"] = ref_path;
        j["floor"] = floor;
        j["area_weighted_mean_reference_radiance"] = mean_ref;
        j["area_weighted_rms_relative_difference"] = rms_rel;
        j["area_weighted_rms_difference"] = rms_abs;
        if (worst)
            j["max_relative_difference"] = {{"index", worst->r->index},
                                            {"name", worst->r->name},
                                            {"side", worst->r->side},
                                            {"value", worst->max_rel}};
        json list = json::array();
        for (const Row& row : rows) {
            list.push_back(
                {{"index", row.r->index},
                 {"name", row.r->name},
                 {"side", row.r->side},
                 {"area", row.r->area},
                 {"test", {row.t->radiance[0], row.t->radiance[1], row.t->radiance[2]}},
                 {"reference", {row.r->radiance[0], row.r->radiance[1], row.r->radiance[2]}},
                 {"difference", {row.abs[0], row.abs[1], row.abs[2]}},
                 {"relative_difference", {row.rel[0], row.rel[1], row.rel[2]}}});
        }
        j["surfaces"] = std::move(list);
        WriteJsonFile(opt.json_out, j);
    }
    return 0;
}

int RunCompare(const CompareOptions& opt) {
    InstallStderrLog(opt.quiet, false);
    if (opt.files.size() != 2)
        throw SettingsError("compare: expected two files, the test and the reference");
    if (!(opt.floor > 0)) throw SettingsError("compare: --floor must be positive");
    CheckOutputDirectory(opt.json_out);
    CheckOutputDirectory(opt.heatmap);
    if (opt.reports) {
        if (!opt.mask.empty() || !opt.heatmap.empty() || !opt.layer.empty())
            throw SettingsError("compare --reports: --mask, --heatmap and --layer apply to images");
        return CompareReports(opt);
    }
    return CompareImageFiles(opt);
}

}  // namespace

void RegisterCompare(CLI::App& app, CommandRegistry& registry) {
    auto opt = std::make_shared<CompareOptions>();
    CLI::App* sub = app.add_subcommand(
        "compare",
        "Compare an image with a reference image (A.exr B.exr), or two solve reports "
        "(--reports A.json B.json); B is the reference");
    sub->add_option("files", opt->files, "Test and reference (images, or reports with --reports)")
        ->required()
        ->expected(2);
    sub->add_flag("--reports", opt->reports,
                  "Compare two `wavelux solve --report` files surface by surface");
    sub->add_option("--mask", opt->mask, "PNG of the image size; non-black pixels are compared");
    sub->add_option("--layer", opt->layer, "Compare this EXR layer instead of the main picture");
    sub->add_option("--json", opt->json_out, "Write the comparison as JSON");
    sub->add_option("--heatmap", opt->heatmap,
                    "Write a PNG false-colour map of the per-pixel relative error");
    sub->add_option("--heatmap-scale", opt->heatmap_scale,
                    "Relative error shown at the top of the heatmap colour bar (default: the 99th "
                    "percentile)");
    sub->add_option("--floor", opt->floor,
                    "Floor of relative-error denominators, as a fraction of the reference mean")
        ->capture_default_str();
    sub->add_option("--limit", opt->limit,
                    "With --reports: print at most this many surfaces (the worst ones)")
        ->capture_default_str();
    sub->add_flag("--quiet,-q", opt->quiet, "Print nothing (use with --json)");
    registry.Add(sub, [opt]() { return RunCompare(*opt); });
}

}  // namespace wavelux::tools
