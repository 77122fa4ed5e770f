// `wavelux info [SCENE] [--json]`: scene statistics.

#include <fmt/format.h>

#include <cstdio>

#include "commands.h"
#include "pipeline/report.h"
#include "terminal.h"

namespace wavelux::tools {

void RegisterInfo(CLI::App& app, CommandRegistry& registry) {
    struct Options {
        std::string scene;
        bool json = false;
    };
    auto opt = std::make_shared<Options>();
    CLI::App* sub = app.add_subcommand("info", "Print scene statistics");
    sub->add_option("scene", opt->scene,
                    "OBJ, MGF or JSON scene, or builtin:NAME (default: builtin:cornell)");
    sub->add_flag("--json", opt->json, "Print the statistics as JSON");
    registry.Add(sub, [opt]() {
        InstallStderrLog(opt->json, false);
        const Scene scene = LoadSceneLogged(opt->scene);
        const nlohmann::json j = SceneStatsJson(scene);
        if (opt->json) {
            std::printf("%s\n", j.dump(2).c_str());
            return 0;
        }
        const SceneStats st = scene.Stats();
        std::printf("scene        %s\n", scene.source.c_str());
        if (scene.flatland)
            std::printf("surfaces     %zu flatland segments (%zu back copies of two-sided)\n",
                        st.surfaces, st.two_sided);
        else
            std::printf(
                "surfaces     %zu (%zu quads, %zu triangles; %zu back copies of two-sided)\n",
                st.surfaces, st.quads, st.triangles, st.two_sided);
        std::printf("emitters     %zu\n", st.emitters);
        std::printf("total area   %.6g\n", st.total_area);
        std::printf("bounds       [%.6g, %.6g, %.6g] .. [%.6g, %.6g, %.6g]\n", st.bounds.lo.x,
                    st.bounds.lo.y, st.bounds.lo.z, st.bounds.hi.x, st.bounds.hi.y, st.bounds.hi.z);
        std::printf("materials    %zu\n", st.materials);
        for (const Material& m : scene.materials) {
            std::printf("  %-16s diffuse [%.3g %.3g %.3g]", m.name.c_str(), m.diffuse.r,
                        m.diffuse.g, m.diffuse.b);
            if (m.IsEmitter())
                std::printf(" emission [%.4g %.4g %.4g]", m.emission.r, m.emission.g, m.emission.b);
            if (m.two_sided) std::printf(" two-sided");
            if (m.phong) std::printf(" phong");
            if (m.ward) std::printf(" ward");
            if (m.ggx) std::printf(" ggx");
            if (m.constant_albedo) std::printf(" constant-albedo");
            std::printf("\n");
        }
        std::printf("warnings     %zu\n", scene.warnings.size());
        for (const auto& w : scene.warnings) std::printf("  %s\n", w.c_str());
        return 0;
    });
}

}  // namespace wavelux::tools
