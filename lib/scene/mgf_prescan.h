#pragma once
// The MGF loader's pre-scan: how many surfaces a file will add, to reserve the surface list
// once (mgf_loader.cpp).

#include <cstddef>
#include <filesystem>

namespace wavelux::mgf {

// Surfaces a file's entities will add, estimated from the first token of every line (a quick
// pre-scan used to reserve memory): a face with k ≤ 4 vertices gives one, a larger one k − 2
// triangles, a primitive its tessellation's count, an include (up to `depth` levels) its
// file's estimate times the instances of its -a/-i arrays. Arrays in xf contexts are not
// expanded, so this is a lower bound for most files.
// `segments` is MgfOptions::sphere_segments. An unreadable file counts 0.
std::size_t EstimateSurfaces(const std::filesystem::path& path, int segments, int depth);

}  // namespace wavelux::mgf
