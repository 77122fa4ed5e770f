// `wavelux convert SCENE --out SCENE.obj`: any loaded scene as OBJ + MTL.

#include <cstdio>

#include "commands.h"
#include "output_files.h"
#include "pipeline/report.h"
#include "scene/obj_writer.h"
#include "terminal.h"

namespace wavelux::tools {

void RegisterConvert(CLI::App& app, CommandRegistry& registry) {
    struct Options {
        std::string scene, out;
        bool quiet = false;
    };
    auto opt = std::make_shared<Options>();
    CLI::App* sub =
        app.add_subcommand("convert", "Write a scene (any supported format) as OBJ + MTL");
    sub->add_option("scene", opt->scene, "OBJ, MGF or JSON scene, or builtin:NAME")->required();
    sub->add_option("--out", opt->out, "Output OBJ file (the MTL is written beside it)")
        ->required();
    sub->add_flag("--quiet,-q", opt->quiet, "No informational output");
    registry.Add(sub, [opt]() {
        InstallStderrLog(opt->quiet, false);
        CheckOutputFile(opt->out, ".obj", "--out must name an .obj file");
        const Scene scene = LoadSceneLogged(opt->scene);
        const ObjWriteStats st = WriteObj(scene, opt->out);
        if (!opt->quiet)
            std::fprintf(stderr, "wrote %s (%zu faces, %zu vertices) and %s (%zu materials)\n",
                         opt->out.c_str(), st.faces, st.vertices, st.mtl_path.c_str(),
                         st.materials);
        return 0;
    });
}

}  // namespace wavelux::tools
