// `wavelux view LIT.glb [--out DIR] [--serve PORT]`: a self-contained walkthrough viewer for a
// solution exported with `solve --export-gltf` — a folder with an HTML page, the three.js build
// the set-up installed from npm and a copy of the glb — optionally served on 127.0.0.1.

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "commands.h"
#include "static_server.h"
#include "terminal.h"
#include "util/error.h"
#include "util/log.h"
#include "viewer_assets.h"

namespace wavelux::tools {
namespace {

namespace fs = std::filesystem;

struct ViewOptions {
    std::string glb, out;
    int serve = -1;  // port; −1: do not serve
    bool quiet = false;
};

// Files of the viewer folder: (source under the viewer assets, destination in the folder).
const std::pair<const char*, const char*> kAssets[] = {
    {"src/index.html", "index.html"},
    {"src/viewer.js", "viewer.js"},
    {"node_modules/three/LICENSE", "three/LICENSE"},
    {"node_modules/three/build/three.module.js", "three/three.module.js"},
    {"node_modules/three/build/three.core.js", "three/three.core.js"},
    {"node_modules/three/examples/jsm/loaders/GLTFLoader.js", "three/addons/loaders/GLTFLoader.js"},
    {"node_modules/three/examples/jsm/utils/BufferGeometryUtils.js",
     "three/addons/utils/BufferGeometryUtils.js"},
    {"node_modules/three/examples/jsm/utils/SkeletonUtils.js",
     "three/addons/utils/SkeletonUtils.js"},
    {"node_modules/three/examples/jsm/controls/OrbitControls.js",
     "three/addons/controls/OrbitControls.js"},
    {"node_modules/three/examples/jsm/loaders/EXRLoader.js", "three/addons/loaders/EXRLoader.js"},
    {"node_modules/three/examples/jsm/libs/fflate.module.js", "three/addons/libs/fflate.module.js"},
    {"node_modules/three/examples/jsm/libs/meshopt_decoder.module.js",
     "three/addons/libs/meshopt_decoder.module.js"},
};
constexpr const char* kMarker = ".wavelux-viewer";

// Checks that `path` is a binary glTF 2.0 file with a readable JSON chunk; returns the JSON.
nlohmann::json ReadGlbJson(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw SceneError(SourceLocation{path, 0, ""},
                         "cannot open the glTF file: " + std::string(std::strerror(errno)));
    std::uint32_t header[5] = {};
    in.read(reinterpret_cast<char*>(header), sizeof header);
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    if (!in || header[0] != 0x46546C67)
        throw SceneError(SourceLocation{path, 0, ""},
                         "not a binary glTF (.glb) file; `wavelux view` shows the files "
                         "`wavelux solve --export-gltf` writes");
    if (header[1] != 2)
        throw SceneError(SourceLocation{path, 0, ""},
                         fmt::format("glTF container version {}; only 2 is supported", header[1]));
    if (ec || header[2] != size)
        throw SceneError(SourceLocation{path, 0, ""},
                         fmt::format("the GLB header says {} bytes but the file has {} "
                                     "(truncated?)",
                                     header[2], ec ? 0 : size));
    if (header[4] != 0x4E4F534A || header[3] > size)
        throw SceneError(SourceLocation{path, 0, ""}, "the GLB's first chunk is not its JSON");
    std::string text(header[3], '\0');
    in.read(text.data(), std::streamsize(text.size()));
    const auto doc = nlohmann::json::parse(text, nullptr, false);
    if (!in || doc.is_discarded() || !doc.is_object())
        throw SceneError(SourceLocation{path, 0, ""}, "the GLB's JSON chunk does not parse");
    if (!doc.contains("meshes"))
        throw SceneError(SourceLocation{path, 0, ""}, "the glTF has no meshes: nothing to show");
    return doc;
}

// The lightmap pages' linear files (OpenEXR) a lightmapped export lists, beside the glb.
std::vector<fs::path> LightmapFiles(const std::string& glb, const nlohmann::json& doc) {
    std::vector<fs::path> files;
    const nlohmann::json* pages = nullptr;
    try {
        pages = &doc.at("scenes").at(0).at("extras").at("wavelux").at("lightmaps").at("pages");
    } catch (const nlohmann::json::exception&) {
        return files;
    }
    for (const nlohmann::json& p : *pages) {
        const std::string name = p.value("file", "");
        // Plain names only: the viewer folder gets them under the same name.
        if (name.empty() || fs::path(name).filename() != fs::path(name)) continue;
        const fs::path file = fs::path(glb).parent_path() / name;
        std::error_code ec;
        if (fs::is_regular_file(file, ec))
            files.push_back(file);
        else
            Log::Warning("{}: lightmap {} is missing; the viewer shows the glb's 8-bit pages", glb,
                         file.string());
    }
    return files;
}

void WriteFolder(const std::string& glb, const std::vector<fs::path>& extra, const fs::path& out) {
    const fs::path assets = ViewerAssetDir();
    for (const auto& [from, to] : kAssets)
        if (!fs::is_regular_file(assets / from))
            throw SettingsError(fmt::format(
                "the viewer needs {} (three.js from npm); run scripts/install-deps.sh, which "
                "installs it with `npm ci` in viewer/, or point WAVELUX_VIEWER_DIR at a viewer "
                "folder that has it",
                (assets / from).string()));
    std::error_code ec;
    if (fs::exists(out, ec) && !fs::exists(out / kMarker, ec))
        throw SettingsError(out.string() +
                            " exists and is not a viewer folder written by `wavelux view`; name "
                            "another with --out");
    const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
    if (!fs::is_directory(parent, ec)) throw IoError(out.string(), "its directory does not exist");
    // Built beside its destination and renamed into place: no partial folder on failure.
    const fs::path tmp = parent / fmt::format(".{}.tmp-{}", out.filename().string(), ::getpid());
    try {
        fs::remove_all(tmp);
        for (const auto& [from, to] : kAssets) {
            fs::create_directories((tmp / to).parent_path());
            fs::copy_file(assets / from, tmp / to);
        }
        fs::copy_file(glb, tmp / "scene.glb");
        nlohmann::json manifest = {{"lightmaps", nlohmann::json::array()}};
        for (const fs::path& f : extra) {
            fs::copy_file(f, tmp / f.filename());
            manifest["lightmaps"].push_back(f.filename().string());
        }
        std::ofstream(tmp / "viewer.json") << manifest.dump(2) << "\n";
        std::ofstream(tmp / kMarker) << "written by wavelux view\n";
        if (fs::exists(out)) fs::remove_all(out);
        fs::rename(tmp, out);
    } catch (const fs::filesystem_error& e) {
        fs::remove_all(tmp, ec);
        throw IoError(out.string(), e.code().message());
    }
}

int RunViewCommand(const ViewOptions& opt) {
    InstallStderrLog(opt.quiet, false);
    const nlohmann::json doc = ReadGlbJson(opt.glb);
    fs::path out = opt.out;
    if (out.empty()) {
        out = fs::path(opt.glb);
        out.replace_extension();
        out += "-viewer";
    }
    if (opt.serve > 65535) throw SettingsError("--serve takes a port number up to 65535");
    WriteFolder(opt.glb, LightmapFiles(opt.glb, doc), out);
    Log::Info("wrote {}", out.string());
    if (opt.serve < 0) {
        if (!opt.quiet)
            std::fprintf(stderr,
                         "wrote %s; browsers load its modules only over HTTP: serve it with "
                         "`wavelux view %s --serve PORT` or any static web server\n",
                         out.c_str(), opt.glb.c_str());
        return 0;
    }
    StaticServer server(out.string(), opt.serve);
    TerminalProgress interrupt(true);  // Ctrl-C ends serving
    std::printf("serving http://127.0.0.1:%d/ (Ctrl-C stops)\n", server.port());
    std::fflush(stdout);
    server.Run([&] { return interrupt.Progress(0); });
    return 0;
}

}  // namespace

#ifndef WAVELUX_VIEWER_DIR
#define WAVELUX_VIEWER_DIR ""
#endif

std::filesystem::path ViewerAssetDir() {
    if (const char* env = std::getenv("WAVELUX_VIEWER_DIR"); env && *env) return env;
    return WAVELUX_VIEWER_DIR;
}

void RegisterView(CLI::App& app, CommandRegistry& registry) {
    auto opt = std::make_shared<ViewOptions>();
    CLI::App* sub = app.add_subcommand(
        "view", "Write (and optionally serve) a browser viewer for a glTF solution");
    sub->add_option("glb", opt->glb, "A .glb written by `wavelux solve --export-gltf`")->required();
    sub->add_option("--out", opt->out, "Viewer folder (default: next to the glb, NAME-viewer)");
    sub->add_option("--serve", opt->serve,
                    "Serve the folder on http://127.0.0.1:PORT/ until Ctrl-C (0: any free port)");
    sub->add_flag("--quiet,-q", opt->quiet, "No informational output");
    registry.Add(sub, [opt]() { return RunViewCommand(*opt); });
}

}  // namespace wavelux::tools
