// `wavelux generate --kind cubes|city|forest|spheres --polygons K [--seed S] --out SCENE.obj`:
// a reproducible large scene as OBJ + MTL, plus SCENE.json (includes the OBJ, adds the camera)
// ready for `wavelux solve SCENE.json`.

#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "large_scene_generator.h"
#include "output_files.h"
#include "scene/obj_writer.h"
#include "terminal.h"
#include "util/error.h"

namespace wavelux::tools {

void RegisterGenerate(CLI::App& app, CommandRegistry& registry) {
    struct Options {
        std::string kind = "cubes", out;
        std::size_t polygons = 10000;
        std::uint64_t seed = 1;
        bool quiet = false, glossy = false;
    };
    auto opt = std::make_shared<Options>();
    CLI::App* sub = app.add_subcommand(
        "generate", "Generate a large test scene (OBJ + MTL + JSON with camera) for clustering");
    sub->add_option("--kind", opt->kind, "cubes, city, forest or spheres")->capture_default_str();
    sub->add_option("--polygons", opt->polygons, "Approximate number of input polygons")
        ->capture_default_str();
    sub->add_option("--seed", opt->seed, "Random seed (same seed, same scene)")
        ->capture_default_str();
    sub->add_option("--out", opt->out, "Output OBJ file (MTL and JSON are written beside it)")
        ->required();
    sub->add_flag("--glossy", opt->glossy,
                  "Phong lobes on the ground and the objects (a glossy test scene)");
    sub->add_flag("--quiet,-q", opt->quiet, "No informational output");
    registry.Add(sub, [opt]() {
        InstallStderrLog(opt->quiet, false);
        const LargeSceneKind kind = ParseLargeSceneKind(opt->kind);
        if (opt->polygons < 64 || opt->polygons > 20'000'000)
            throw SettingsError("--polygons must be in 64 … 20,000,000");
        CheckOutputFile(opt->out, ".obj", "--out must name an .obj file");
        const std::filesystem::path out(opt->out);
        const Scene scene = GenerateLargeScene(kind, opt->polygons, opt->seed, opt->glossy);
        const ObjWriteStats st = WriteObj(scene, opt->out);
        std::filesystem::path json_path = out;
        json_path.replace_extension(".json");
        const Camera& c = scene.camera;
        const nlohmann::json j = {{"include", {out.filename().string()}},
                                  {"camera",
                                   {{"eye", {c.eye.x, c.eye.y, c.eye.z}},
                                    {"target", {c.target.x, c.target.y, c.target.z}},
                                    {"up", {c.up.x, c.up.y, c.up.z}},
                                    {"fov_deg", c.fov_deg},
                                    {"width", 512},
                                    {"height", 384}}}};
        WriteJsonFile(json_path.string(), j);
        if (!opt->quiet)
            std::fprintf(stderr, "wrote %s (%zu faces), %s and %s\n", opt->out.c_str(), st.faces,
                         st.mtl_path.c_str(), json_path.string().c_str());
        return 0;
    });
}

}  // namespace wavelux::tools
