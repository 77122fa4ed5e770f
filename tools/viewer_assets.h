#pragma once
// Where `wavelux view` finds the viewer's page and the three.js build npm installed: the
// WAVELUX_VIEWER_DIR environment variable, else the source tree's viewer/ (compiled in).

#include <filesystem>

namespace wavelux::tools {

std::filesystem::path ViewerAssetDir();

}  // namespace wavelux::tools
