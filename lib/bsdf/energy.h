#pragma once
// Energy conservation of materials: a surface may not reflect more light than it receives, so
// its diffuse part plus its glossy lobe must reflect less than all of it from every incoming
// direction (the directional albedo ρ_d + a_g(ω) < 1 per channel). Otherwise a closed scene's
// iteration diverges. Phong, GGX and the constant-albedo lobe are checked from 0° to 85°;
// Ward's albedo grows without bound toward grazing for every α (a limitation of the model), so
// it is checked from 0° to 45°, where its normalisation holds.

#include "scene/material.h"

namespace wavelux {

struct Scene;

// Throws SceneError (at the material's origin) when a material's albedo is, within three
// standard errors of its estimate (stratified importance sampling), at least 1 at one of the
// checked directions.
void CheckEnergyConservation(const Material& material);
// The same for every material a surface of `scene` uses.
void CheckEnergyConservation(const Scene& scene);

}  // namespace wavelux
