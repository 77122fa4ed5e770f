#pragma once
// OpenEXR output and input of linear RGB pictures. The main picture is stored as channels R, G,
// B and each named layer as <name>.R, <name>.G, <name>.B, all 32-bit float with lossless ZIP
// compression, so values round-trip bit-exactly. OpenEXR itself stays an implementation detail.

#include <string>
#include <utility>
#include <vector>

#include "io/image.h"

namespace wavelux {

// Writes `main` plus the named `layers` (same size as `main`, distinct non-empty names)
// atomically: the target is replaced only once the whole file has been written. Throws IoError.
void WriteExr(const std::string& path, const Image& main,
              const std::vector<std::pair<std::string, const Image*>>& layers = {});
void WriteExr(const std::string& path, const ImageLayers& images);

// Reads the main RGB picture (layer == "") or the named layer, converting half or integer
// channels to float. The picture covers the file's data window, whose top-left corner becomes
// (0, 0). Throws SceneError (an unreadable input), naming the file, if it cannot be read or
// lacks the channels.
Image ReadExr(const std::string& path, const std::string& layer = "");

// Names of the layers (channel-name prefixes) present in the file, sorted; the main layer is
// not listed. Throws IoError.
std::vector<std::string> ListExrLayers(const std::string& path);

}  // namespace wavelux
