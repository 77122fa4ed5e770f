#pragma once
// Scene loading: one entry point that dispatches on the file kind, plus the individual
// loaders. Every loader throws SceneError naming the file and line (or JSON path) on bad
// input and returns a finalized Scene.

#include <string>

#include "scene/scene.h"

namespace wavelux {

// Names of built-in scenes accepted by LoadScene ("builtin:cornell", ...).
std::vector<std::string> BuiltinSceneNames();

// A camera that frames the scene's bounding box from the −z side (used when a file has none).
Camera FramingCamera(const Scene& scene);
// The framing camera of a z-up scene (MGF): outside the bounding box on its −y side at the
// height of its centre, looking horizontally (+y) at the centre with +z up, far enough for the
// box's bounding sphere to fit the 45° vertical field of view, its near clip plane 1% of the
// box's depth inside the box (a cutaway through the front wall of a closed room).
Camera FramingCameraZUp(const Scene& scene);

// Limits a load keeps to (see Scene::max_surfaces).
struct SceneLimits {
    std::size_t max_surfaces = kMaxSceneSurfaces;
};

// Loads `spec`: an .obj, .mgf, .gltf, .glb or .json file, or "builtin:NAME"; an empty spec is the
// built-in Cornell box. The returned scene is finalized.
Scene LoadScene(const std::string& spec, const SceneLimits& limits = {});

// Adds the surfaces and materials of an OBJ (+MTL) file to `scene` (not finalized).
void LoadObjInto(const std::string& path, Scene& scene);
// Options of the MGF loader (Materials and Geometry Format, Ward 1995).
struct MgfOptions {
    // Segments around every circular primitive (sph, cyl, cone, ring, torus); spheres use
    // half as many latitude bands and the torus tube half as many segments. At least 3.
    int sphere_segments = 24;
};

// Adds the surfaces and materials of an MGF file (and the files it includes) to `scene`
// (not finalized). MGF units are metres; see mgf_entities.h for colour and unit conversions.
void LoadMgfInto(const std::string& path, Scene& scene, const MgfOptions& options = {});
// Adds the triangle meshes, materials and (first perspective) camera of a glTF 2.0 file
// (.gltf or .glb) to `scene` (not finalized); see gltf_loader.cpp for the material mapping.
void LoadGltfInto(const std::string& path, Scene& scene);
// Loads a JSON scene file (see README "Scene format"); finalized.
Scene LoadJsonScene(const std::string& path, const SceneLimits& limits = {});
// The classic Cornell box (Cornell University measurements, 555-unit box), finalized.
Scene BuiltinCornellBox();
// The Cornell box with a modified-Phong floor and a Ward-glossy tall block when `glossy`.
Scene BuiltinCornellBox(bool glossy);

}  // namespace wavelux
