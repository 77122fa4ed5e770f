#pragma once
// The resolutions and adaptivity of glossy radiance (radiance/glossy_transport.h).

#include "bsdf/lobe_resolution.h"

namespace wavelux {

struct GlossySettings {
    int min_resolution = 8;  // directional bins per side, a power of two
    // A power of two ≥ min_resolution; lobes it cannot resolve are sharp.
    int max_resolution = kMaxDirectionalResolution;
    // Bins per side of each of the two hemisphere squares (world z ≥ 0 and z < 0) on which a
    // cluster keeps its glossy radiant intensity (Ω-links), a power of two.
    int cluster_resolution = 16;
    // Directional adaptivity: elements start from start_resolution² cells (a power of two,
    // capped at the surface's resolution) and split cells where the solution needs them;
    // false keeps every element at its surface's full grid.
    bool adaptive = true;
    int start_resolution = 4;
};

}  // namespace wavelux
