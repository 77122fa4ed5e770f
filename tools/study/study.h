#pragma once
// `wavelux study clustering`: the error and cost of volume clustering. Every scene is solved at
// every ε three ways — no clustering, isotropic clusters, oriented clusters — with the solve
// defaults otherwise, and each run is compared against a reference:
//   REPORT.json  a `wavelux solve --report`: per-surface radiance, matched by surface index;
//   IMAGE.exr    an image of the scene camera: each run is rendered by final gather and compared
//                by relative RMSE;
//   (none)       a fine solve at min(ε)/4, unclustered when the scene is small enough for it,
//                oriented otherwise.
// Per-surface errors are |L − L_ref| / L_ref of the RGB-mean radiance over the surfaces whose
// reference radiance is above 1e-6 × the largest.
//
// The records the study's parts share: references.cpp reads a given reference, runs.cpp
// solves and measures, outputs.cpp renders the tables, JSON and plots, and study_command.cpp
// checks the options and writes the files.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/image.h"
#include "pipeline/settings.h"
#include "plot.h"
#include "scene/scene.h"
#include "util/interrupter.h"

namespace wavelux::tools::study {

inline constexpr const char* kModes[] = {"none", "isotropic", "oriented"};
// Surfaces whose reference radiance is at most this fraction of the largest are not compared
// (relative errors of black surfaces are meaningless).
inline constexpr double kDarkSurfaceFraction = 1e-6;
// Final gather of each run against an image reference: modest, like `solve`'s defaults.
inline constexpr int kGatherSpp = 4;
inline constexpr int kGatherShadowRays = 8;

// ---- references (references.cpp) ----------------------------------------------------------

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
    // A sentence for the Markdown, and the name the JSON gives the kind.
    std::string Describe() const;
    const char* KindName() const;
};

// The reference `path` of `scene`: a solve report (.json) of the same scene or an image (.exr)
// of its camera. Throws SettingsError (or SceneError, located) when it is neither or does not
// match the scene.
SceneReference ReadReference(const std::string& path, const Scene& scene);

// ---- runs (runs.cpp) -----------------------------------------------------------------------

struct Errors {
    double rms = std::numeric_limits<double>::quiet_NaN();
    double max = std::numeric_limits<double>::quiet_NaN();
    double area_mean = std::numeric_limits<double>::quiet_NaN();  // image: MARE
    std::size_t compared = 0, skipped = 0;                        // surfaces or pixels
};

struct RunRow {
    double eps = 0;
    std::string mode;
    bool skipped = false;
    std::string skip_reason;
    std::size_t elements = 0, links = 0, surface_links = 0, cluster_links = 0, clusters = 0;
    nlohmann::json links_by_kind;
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

// The `wavelux solve` defaults at `eps` with clustering `clustering` (a mode of kModes).
SolveSettings StudySettings(double eps, const std::string& clustering);

// Solves st.scene at a fraction of the smallest ε of the sweep, unclustered when it has at most
// `max_unclustered` surfaces and oriented otherwise, into st.reference.
void ComputeFineReference(SceneStudy& st, double min_eps, std::size_t max_unclustered,
                          Interrupter* progress);

// One run: st.scene at `eps` with clustering `mode`, its counts, phase times, peak memory and
// errors against st.reference; a skipped row for an unclustered run of more than
// `max_unclustered` surfaces.
RunRow StudyRun(const SceneStudy& st, double eps, const std::string& mode,
                std::size_t max_unclustered, Interrupter* progress);

// ---- outputs (outputs.cpp) -----------------------------------------------------------------

// k² in short form for the skip notes: "4.0e8".
std::string PairCount(std::size_t k);

// The Markdown report: the settings, the columns' meaning and a table per scene.
std::string StudyMarkdown(const std::vector<SceneStudy>& studies, const std::vector<double>& eps,
                          std::size_t max_unclustered);
// Every number of the study, with the options that shaped it.
nlohmann::json StudyJson(const std::vector<SceneStudy>& studies, const std::vector<double>& eps,
                         std::size_t max_unclustered, int threads);
// Error against total seconds, one polyline per scene and mode.
PlotSpec ErrorVsTimePlot(const std::vector<SceneStudy>& studies);
// Links against k (one polyline per mode and ε), or against ε for a single scene.
PlotSpec LinksPlot(const std::vector<SceneStudy>& studies, const std::vector<double>& eps);

}  // namespace wavelux::tools::study
