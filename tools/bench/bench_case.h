#pragma once
// A benchmark case of `wavelux bench`: a name and a function that runs the case once and
// returns its metrics. Each suite's file returns its list of cases; bench_command.cpp runs them.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace wavelux::tools {

struct BenchCase {
    std::string name;
    // Runs once and returns the case's metrics (counts, errors, phase times).
    std::function<nlohmann::json()> run;
};

// `visibility`: occlusion rays per second through the BVH on the Cornell box and on 100k
// random triangles, on one thread and on all.
std::vector<BenchCase> VisibilityCases();

// `solve`: hierarchical radiosity on the Cornell box at the defaults and finer: links,
// iterations, phase times and the per-surface error against a much finer solution.
std::vector<BenchCase> SolveCases();

// `gather`: final gathers of the Cornell box at 256×256 (1 to 16 spp, from the emitters or from
// all sources, of the default and of a fine solution) and a path-tracer sweep, against a
// path-traced reference.
std::vector<BenchCase> GatherCases();

// `wavelet`: haar, f2, m2, m3 on the Cornell box and on two parallel squares over an ε sweep,
// errors against a fine reference, and which basis reaches 1% error cheapest.
std::vector<BenchCase> WaveletCases();

// `clustering`: generated city scenes, k = 1k … 256k input polygons, oriented clusters (and
// unclustered up to 4k): links, elements, phase times, memory, and fitted growth exponents.
std::vector<BenchCase> ClusteringCases();

// `glossy`: the glossy Cornell box at 256×256: the radiance solve (coefficients, links, phase
// times, memory), final gathers from two views against path-traced references, and the path
// tracer's time to the same error on the second view.
std::vector<BenchCase> GlossyCases();

// `io`: loading the example MGF scenes (when they are there) and generated 10^6-face MGF and
// glTF files: load time, faces per second and peak memory.
std::vector<BenchCase> IoCases();

// `export`: glTF export of the solved Cornell box, a solved 10^4-polygon city and a synthetic
// 10^6-element solution: time and size per million elements, and the viewer's frame time for
// the 10^6-element file in headless Chromium when it is installed.
std::vector<BenchCase> ExportCases();

}  // namespace wavelux::tools
