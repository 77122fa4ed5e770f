// wavelux: the command-line program. Each subcommand lives in its own file and registers
// itself here; this file owns error handling and exit codes.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <new>

#include "commands.h"
#include "io/output_transaction.h"
#include "util/check.h"
#include "util/error.h"
#include "util/log.h"

int main(int argc, char** argv) {
    using namespace wavelux;
    CLI::App app{"wavelux: hierarchical and wavelet global illumination"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "wavelux 0.1.0");
    tools::CommandRegistry registry;
    tools::RegisterInfo(app, registry);
    tools::RegisterBench(app, registry);
    tools::RegisterSolve(app, registry);
    tools::RegisterReference(app, registry);
    tools::RegisterCompare(app, registry);
    tools::RegisterConvert(app, registry);
    tools::RegisterGenerate(app, registry);
    tools::RegisterFlatland(app, registry);
    tools::RegisterStudy(app, registry);
    tools::RegisterSettings(app, registry);
    tools::RegisterView(app, registry);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    }
    try {
        // A command's outputs are renamed into place together once it succeeded; on an error
        // or a cancellation none is left.
        OutputTransaction outputs;
        const int code = registry.Run();
        if (code == 0) outputs.Commit();
        return code;
    } catch (const SceneError& e) {
        std::fprintf(stderr, "wavelux: error: %s\n", e.what());
        return 2;
    } catch (const SettingsError& e) {
        std::fprintf(stderr, "wavelux: error: %s\n", e.what());
        return 2;
    } catch (const IoError& e) {
        std::fprintf(stderr, "wavelux: error: %s\n", e.what());
        return 3;
    } catch (const DivergenceError& e) {
        std::fprintf(stderr, "wavelux: error: %s\n", e.what());
        return 4;
    } catch (const Cancelled&) {
        std::fprintf(stderr, "wavelux: cancelled\n");
        return 130;
    } catch (const InternalError& e) {
        std::fprintf(stderr, "wavelux: internal error (a bug in wavelux; please report it): %s\n",
                     e.what());
        return 70;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr,
                     "wavelux: error: out of memory (set --memory-budget or reduce the image)\n");
        return 5;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "wavelux: internal error (a bug in wavelux; please report it): %s\n",
                     e.what());
        return 70;
    }
}
