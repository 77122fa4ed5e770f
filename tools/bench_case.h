#pragma once
// A benchmark case of `wavelux bench`: a name and a function that runs the case once and
// returns its metrics. Suites in their own files return lists of cases.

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

}  // namespace wavelux::tools
