// The solve pipeline (lib/pipeline): the settings table checks every value against its range
// once, for the command line and a scene file's "solver" block alike (messages naming the flag,
// or the file and the JSON path), the README's option table is the table's, and the auto rules
// resolve as documented.

#include <catch2/catch.hpp>

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "pipeline/report.h"
#include "pipeline/settings.h"
#include "pipeline/solve_run.h"
#include "scene/loader.h"
#include "test_util.h"
#include "util/error.h"
#include "util/timer.h"

using namespace wavelux;
using Catch::Matchers::Contains;

namespace {
SolveSettings Applied(const char* key, const char* text) {
    SolveSettings s;
    std::string flag = "--";
    flag.append(key);
    ApplySetting(s, *FindSetting(key), text, flag);
    return s;
}

Scene WithSolverBlock(const test::TempDir& dir, const std::string& block) {
    return LoadScene(dir.Write("scene.json", R"({"surfaces": [
        {"name": "a", "quad": [[0,0,0], [1,0,0], [1,1,0], [0,1,0]], "material": "m"}],
        "materials": {"m": {"diffuse": [0.5, 0.5, 0.5], "emission": [1, 1, 1]}},
        "solver": )" + block + "}"));
}
}  // namespace

TEST_CASE("settings: every default is valid and its text round-trips", "[pipeline]") {
    const SolveSettings defaults;
    for (const SettingSpec& spec : SettingTable()) {
        INFO(spec.key);
        const std::string text = spec.text(defaults);
        CHECK(spec.Check(text).empty());
        SolveSettings copy;
        spec.assign(copy, text);
        CHECK(spec.text(copy) == text);
        CHECK(FindSetting(spec.key) == &spec);
        CHECK(spec.flag.substr(0, 2) == "--");
    }
    CHECK(FindSetting("no_such_setting") == nullptr);
}

TEST_CASE("settings: values outside their range are refused, naming the flag", "[pipeline]") {
    CHECK(Applied("eps", "0.001").eps == 0.001);
    CHECK(Applied("max_iterations", "12").max_iterations == 12);
    CHECK(Applied("basis", "m3").basis == BasisKind::M3);
    CHECK(Applied("oracle", "ff").oracle == OracleKind::FormFactor);
    CHECK_FALSE(Applied("oracle", "auto").oracle.has_value());
    CHECK(Applied("importance", "on").importance);
    CHECK(Applied("seed", "18446744073709551615").seed == 18446744073709551615ull);
    CHECK(Applied("exposure", "-2.5").exposure == -2.5);
    // Not finite, out of range, negative counts, fractions for counts, unknown names.
    CHECK_THROWS_WITH(Applied("eps", "inf"), Contains("--eps: expected a finite number"));
    CHECK_THROWS_WITH(Applied("eps", "nan"), Contains("--eps: expected a finite number"));
    CHECK_THROWS_WITH(Applied("eps", "0"), Contains("--eps: must be in (0, 10]"));
    CHECK_THROWS_WITH(Applied("eps", "1e-3x"), Contains("expected a finite number"));
    CHECK_THROWS_WITH(Applied("min_area", "1"), Contains("--min_area: must be in [0, 1)"));
    CHECK_THROWS_WITH(Applied("threads", "-3"), Contains("must be an integer in 0 … 4096"));
    CHECK_THROWS_WITH(Applied("spp", "0"), Contains("must be an integer in 1 … 65536"));
    CHECK_THROWS_WITH(Applied("max_links", "-1"), Contains("must be an integer in 0"));
    CHECK_THROWS_WITH(Applied("max_iterations", "2.5"), Contains("expected an integer"));
    CHECK_THROWS_WITH(Applied("seed", "-1"), Contains("must be an integer in 0 … 2⁶⁴ − 1"));
    CHECK_THROWS_WITH(Applied("width", "100000"), Contains("0 … 16384"));
    CHECK_THROWS_WITH(Applied("exposure", "nan"), Contains("expected a finite number"));
    CHECK_THROWS_WITH(Applied("solver", "gs"),
                      Contains("must be jacobi, gauss-seidel or southwell (got 'gs')"));
    CHECK_THROWS_AS(Applied("basis", "m7"), SettingsError);
}

TEST_CASE("settings: a scene's solver block is checked by the same table, located", "[pipeline]") {
    test::TempDir dir;
    SolveSettings s;
    ApplySolverBlock(s, WithSolverBlock(dir, R"({"eps": 0.01, "basis": "m2", "seed": 7})"));
    CHECK(s.eps == 0.01);
    CHECK(s.basis == BasisKind::M2);
    CHECK(s.seed == 7);
    auto refused = [&](const std::string& block) {
        SolveSettings t;
        ApplySolverBlock(t, WithSolverBlock(dir, block));
    };
    CHECK_THROWS_WITH(refused(R"({"eps": -1})"),
                      Contains("scene.json: /solver/eps: must be in (0, 10]"));
    CHECK_THROWS_WITH(refused(R"({"max_links": -5})"),
                      Contains("/solver/max_links: must be an integer in 0"));
    CHECK_THROWS_WITH(refused(R"({"eps": "small"})"), Contains("/solver/eps: expected a number"));
    CHECK_THROWS_WITH(refused(R"({"basis": 3})"), Contains("/solver/basis: expected a string"));
    CHECK_THROWS_WITH(refused(R"({"epsilon": 0.1})"),
                      Contains("/solver/epsilon: unknown solver setting"));
    CHECK_THROWS_WITH(refused(R"({"spp": 16})"),
                      Contains("/solver/spp: a setting of the image, not of the solve"));
    CHECK_THROWS_AS(refused(R"({"eps": -1})"), SceneError);
}

TEST_CASE("settings: the README's option table is the settings table", "[pipeline]") {
    std::ifstream in(std::string(WAVELUX_SOURCE_DIR) + "/README.md");
    REQUIRE(in);
    std::stringstream readme;
    readme << in.rdbuf();
    CHECK_THAT(readme.str(), Contains(SettingsMarkdown()));
}

TEST_CASE("pipeline: the auto rules resolve as documented", "[pipeline]") {
    SolveSettings s;
    const Scene cornell = BuiltinCornellBox();
    CHECK(ResolveClustering(s, cornell) == ClusteringMode::None);
    CHECK(ResolveTransport(s, cornell) == TransportMode::Radiosity);
    CHECK(ResolveOracle(s) == OracleKind::Bf);
    s.basis = BasisKind::M2;
    CHECK(ResolveOracle(s) == OracleKind::Interpolation);
    // Glossy materials: radiance with the haar basis, radiosity (with a warning) otherwise;
    // an explicit radiance transport that cannot run is refused.
    const Scene glossy = LoadScene("builtin:cornell-glossy");
    SolveSettings g;
    CHECK(ResolveTransport(g, glossy) == TransportMode::Radiance);
    g.basis = BasisKind::M2;
    CHECK(ResolveTransport(g, glossy) == TransportMode::Radiosity);
    g.transport = TransportMode::Radiance;
    CHECK_THROWS_WITH(ResolveTransport(g, glossy), Contains("needs --basis haar"));
    g.basis = BasisKind::Haar;
    CHECK_THROWS_WITH(ResolveTransport(g, cornell), Contains("has no glossy material"));
    // Clustering above kAutoClusterSurfaces surfaces, not for the southwell solver.
    Scene big;
    big.AddMaterial(test::MakeMaterial("grey", 0.5f, 1.0f));
    for (std::size_t i = 0; i <= kAutoClusterSurfaces; ++i)
        big.AddPolygon({{double(i), 0, 0}, {i + 0.5, 0, 0}, {i + 0.5, 1, 0}, {double(i), 1, 0}}, 0,
                       fmt::format("q{}", i), {});
    big.Finalize();
    SolveSettings c;
    CHECK(ResolveClustering(c, big) == ClusteringMode::Oriented);
    c.solver = SolverKind::Southwell;
    CHECK(ResolveClustering(c, big) == ClusteringMode::None);
    c.solver = SolverKind::Jacobi;
    c.clustering = ClusteringMode::Isotropic;
    CHECK(ResolveClustering(c, cornell) == ClusteringMode::Isotropic);
    // Combinations single values cannot check.
    SolveSettings imp;
    imp.importance = true;
    imp.multigrid = 1;
    CHECK_THROWS_WITH(CheckCombinations(imp), Contains("needs --multigrid 2 or more"));
}

TEST_CASE("pipeline: a memory budget caps the links, one below the resident set is refused",
          "[pipeline]") {
    const Scene cornell = BuiltinCornellBox();
    SolveSettings s;
    s.eps = 1e-5;
    const SolveRun free = RunSolve(cornell, s, nullptr);
    const double resident = double(CurrentRssBytes());
    // Room for about 30 000 links of 3 × (link + record + 12) bytes above what is resident.
    s.memory_budget = (resident + 30000.0 * 3 * double(free.system->BytesPerLink() + 12)) / 1e9;
    const SolveRun capped = RunSolve(cornell, s, nullptr);
    INFO("free " << free.system->links().size() << " links, capped "
                 << capped.system->links().size());
    CHECK(capped.result.budget_reached);
    CHECK(capped.system->links().size() < free.system->links().size() / 2);
    CHECK(SolveReportJson(capped)["budget_reached"] == true);
    s.memory_budget = 1e-6;
    CHECK_THROWS_WITH(RunSolve(cornell, s, nullptr), Contains("more than --memory-budget"));
}

TEST_CASE("pipeline: what glossy elements hold leaves fewer links under a memory budget",
          "[pipeline][glossy][slow]") {
    // The glossy Cornell box's elements each keep directional rows (radiance/glossy_transport.h)
    // that grow with the elements, not the links. Under a budget, each multigrid pass's link
    // cap is what the plan allowed the links less what the nodes and modules grew by since the
    // plan, so the caps fall below the plan's as the elements add rows, and no pass adds links
    // past its cap (a pass keeps the links it starts with, so it ends with at most the larger
    // of its cap and those).
    const Scene glossy = LoadScene("builtin:cornell-glossy");
    SolveSettings s;
    const SolveRun free = RunSolve(glossy, s, nullptr);
    REQUIRE(StructureBytes(*free.system) - free.memory.structure > 1e6);  // worth counting
    // A budget with room for half the links the free solve made, above what is resident.
    const double resident = double(CurrentRssBytes());
    const double per_link = free.memory.per_link;
    s.memory_budget =
        (resident + free.memory.images + 0.5 * double(free.system->links().size()) * per_link) /
        1e9;
    const SolveRun capped = RunSolve(glossy, s, nullptr);
    const std::vector<RefineStats>& passes = capped.result.refinements;
    REQUIRE(passes.size() == 3);
    INFO("free " << free.system->links().size() << " links; plan cap " << capped.memory.link_cap
                 << "; passes: " << passes[0].links << " / " << passes[0].max_links << ", "
                 << passes[1].links << " / " << passes[1].max_links << ", " << passes[2].links
                 << " / " << passes[2].max_links);
    CHECK(capped.result.budget_reached);
    CHECK(passes[0].max_links == capped.memory.link_cap);  // nothing has grown yet
    CHECK(passes[0].links <= passes[0].max_links);
    for (std::size_t i = 1; i < passes.size(); ++i)
        CHECK(passes[i].links <= std::max<std::uint64_t>(passes[i].max_links, passes[i - 1].links));
    CHECK(passes[1].max_links < capped.memory.link_cap);
    CHECK(passes[2].max_links < passes[1].max_links);
    CHECK(capped.system->links().size() < free.system->links().size() / 2);
}

TEST_CASE("pipeline: the divergence error names the brightest surface", "[pipeline]") {
    // An emitter (L_e = 1, B = π) above a receiver of ρ = 0.5: the receiver's radiosity is
    // ρ π F at its elements (F < 1, Lambert's form factor), so it is the brightest non-emitter,
    // named with its origin, at most ρ = 0.5 times the emitter's radiosity.
    Scene scene;
    const auto rec = scene.AddMaterial(test::MakeMaterial("receiver", 0.5f));
    const auto em = scene.AddMaterial(test::MakeMaterial("emitter", 0.0f, 1.0f));
    scene.AddPolygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, rec, "floor",
                     {"room.obj", 7, {}});
    scene.AddPolygon({{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}, em, "lamp", {"room.obj", 9, {}});
    scene.Finalize();
    SolveSettings settings;
    settings.eps = 1e-3;
    const SolveRun run = RunSolve(std::move(scene), settings, nullptr);
    const std::string text = BrightestSurface(run);
    INFO(text);
    CHECK(text.rfind("; the brightest is surface 'floor' (room.obj:7), at 0.", 0) == 0);
    CHECK(text.find("× the brightest emitter's radiosity") != std::string::npos);
}
