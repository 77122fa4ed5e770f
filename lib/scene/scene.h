#pragma once
// The scene model every module reads: input surfaces (planar quads and triangles), materials
// and a camera. Loaders build it; Finalize() checks it and derives what the rest needs.
//
// Flatland scenes (`flatland` = true) are the same Scene whose surfaces are all segments
// (Polygon count 2) in the z = 0 plane: "area" is length, the normal is the segment's
// direction rotated by +90° about +z (Polygon). Hierarchy, basis, refiner, solver and
// Visibility (which extrudes segments along z) take them as they are; the renderers do not.

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "geometry/polygon.h"
#include "scene/material.h"

namespace wavelux {

struct Camera {
    Vec3 eye{278, 273, -800};
    Vec3 target{278, 273, 0};
    Vec3 up{0, 1, 0};
    double fov_deg = 39.3077;  // vertical field of view
    // Nothing nearer than this along the view axis is seen (a cutaway: the z-up framing
    // camera looks into a closed room through its front wall); 0 for JSON cameras.
    double near_clip = 0;
    int width = 512;
    int height = 512;
};

// `camera` rendering `width` × `height` pixels; a size of 0 keeps the aspect ratio from the
// other (both 0: unchanged). Throws SettingsError for negative sizes.
Camera WithImageSize(Camera camera, int width, int height);

struct Scene;
// Throws SceneError (naming the scene) when it has no surface, after degenerate ones were
// dropped: there is nothing to solve or render.
void RequireSurfaces(const Scene& scene);

// Text shared by many surfaces (object names, source file names), interned in the scene's
// TextPool: a surface holds one pointer instead of its own heap strings, so loading and
// copying millions of surfaces allocates nothing per surface. Reads like a const string.
class SharedText {
  public:
    SharedText() = default;
    const std::string& str() const { return p_ ? *p_ : Empty(); }
    operator const std::string&() const { return str(); }
    const char* c_str() const { return str().c_str(); }
    bool empty() const { return str().empty(); }
    std::size_t size() const { return str().size(); }
    std::size_t find(std::string_view s) const { return str().find(s); }
    friend bool operator==(const SharedText& a, std::string_view b) { return a.str() == b; }
    friend bool operator==(const SharedText& a, const SharedText& b) { return a.str() == b.str(); }

  private:
    friend class TextPool;
    explicit SharedText(const std::string* p) : p_(p) {}
    static const std::string& Empty();
    const std::string* p_ = nullptr;
};

std::ostream& operator<<(std::ostream& os, const SharedText& text);

// The interned strings of a scene; shared by copies of the scene, so their texts stay valid.
class TextPool {
  public:
    SharedText Intern(std::string_view text);

  private:
    std::unordered_set<std::string> texts_;
    const std::string* last_ = nullptr;  // consecutive surfaces usually share a name
};

// Where a surface came from (file, line, JSON path), interned.
struct SurfaceOrigin {
    SharedText file;
    int line = 0;
    SharedText json_path;
    SourceLocation ToLocation() const { return {file.str(), line, json_path.str()}; }
};

struct Surface {
    SharedText name;  // source object/group name
    // Planar triangle or quad, counter-clockwise seen from the front; or a flatland segment.
    Polygon shape;
    std::uint32_t material = 0;
    Vec3 normal;  // unit front normal
    double area = 0;
    SurfaceOrigin origin;  // file and line it came from
    // Two-sided surfaces appear twice: the front and a mirrored back copy. `twin` links them.
    std::int32_t twin = -1;
    // Index into Scene::shading_normals, or −1: shaded with the geometric normal (flat).
    std::int32_t shading_normals = -1;
    bool back_side = false;
};

// Unit shading normals at a surface's vertices (in its shape's vertex order, on its front side),
// interpolated across it like its parameterization (barycentric on triangles, bilinear on
// quads). They bend the shading frame of the final gather and the path tracer; transport keeps
// the geometric normal.
struct VertexNormals {
    Vec3 n[4];
};

struct SceneStats {
    std::size_t surfaces = 0, quads = 0, triangles = 0, segments = 0, emitters = 0, two_sided = 0;
    std::size_t materials = 0;
    double total_area = 0;
    Bounds3 bounds;
};

// One entry of a scene file's "solver" block, kept as given for the solve pipeline to check
// (pipeline/settings.h): its key, its value as text (a number in its shortest round-trip form,
// a string's contents, "true"/"false") and the JSON type it had.
struct SceneSetting {
    enum class Kind : std::uint8_t { Number, String, Boolean, Other };
    std::string key, value;
    Kind kind = Kind::Other;
};

// The default of Scene::max_surfaces: beyond the memory of one machine (a surface and its
// hierarchy take about 1 KB) and within the 32-bit node indices of the solver.
inline constexpr std::size_t kMaxSceneSurfaces = 50'000'000;

struct Scene {
    std::string source;  // file name or "builtin:cornell"
    std::vector<Material> materials;
    std::vector<Surface> surfaces;
    Camera camera;
    bool has_camera = false;
    std::vector<std::string> warnings;
    // Solver settings given by the scene file, in file order.
    std::vector<SceneSetting> solver_settings;
    // Flatland scene: every surface is a segment in z = 0 (AddSegment); no polygons.
    bool flatland = false;
    // Surface names and origins live here (shared by copies of the scene).
    std::shared_ptr<TextPool> text = std::make_shared<TextPool>();
    // The most surfaces the scene's files may add (before Finalize's back copies): AddPolygon
    // and AddSegment throw SceneError at the next one, naming the limit, so a small file that
    // expands to billions of polygons (nested MGF arrays, huge tessellations) stops early.
    std::size_t max_surfaces = kMaxSceneSurfaces;
    // Shading normals of the surfaces that have them (Surface::shading_normals).
    std::vector<VertexNormals> shading_normals;

    // Adds a material and returns its index; a material of the same name is replaced.
    std::uint32_t AddMaterial(Material m);
    // Index of the named material, or -1.
    std::int64_t FindMaterial(const std::string& name) const;

    // Adds a polygon of any vertex count as one or more surfaces: planar convex quads stay one
    // quad, non-planar or non-convex quads and larger polygons are triangulated, zero-area
    // pieces are dropped with a warning. Throws SceneError on non-finite coordinates.
    // `normals`, empty or one per vertex, are its shading normals: normalized, turned to the
    // polygon's front side when they point away from it on average; zero ones, or all equal
    // to the geometric normal, leave it flat. Non-finite normals throw SceneError.
    void AddPolygon(const std::vector<Vec3>& vertices, std::uint32_t material,
                    const std::string& name, const SourceLocation& origin,
                    std::span<const Vec3> normals = {});
    // Makes room for `more` surfaces beyond the current ones (at least doubling the capacity),
    // so a loader that knows its face count allocates the list once; include the back copies
    // Finalize will add. On Linux the storage is advised for transparent huge pages.
    void ReserveSurfaces(std::size_t more);

    // Adds a flatland segment a → b (z = 0, facing (−dy, dx)) and marks the scene flatland.
    // Throws SceneError on non-finite or non-zero z coordinates, zero length, or when the
    // scene already has polygons (AddPolygon likewise refuses segments' scenes).
    void AddSegment(const Vec2& a, const Vec2& b, std::uint32_t material, const std::string& name,
                    const SourceLocation& origin);

    // Validates materials, creates back copies of two-sided surfaces, computes normals and
    // areas. Call once after loading; afterwards the surface list is fixed.
    void Finalize();
    bool finalized() const { return finalized_; }

    // The unit shading normal of surface `s` at parameter `uv` (Polygon::ParameterOf), or at
    // point p of it: the interpolated vertex normals, or the geometric normal where the surface
    // has none or the interpolation leaves its front side.
    Vec3 ShadingNormal(std::uint32_t s, const Vec2& uv) const;
    Vec3 ShadingNormalAt(std::uint32_t s, const Vec3& p) const;

    SceneStats Stats() const;
    double TotalArea() const;
    Bounds3 Bounds() const;

  private:
    // Throws SceneError at `origin` when the scene already holds max_surfaces surfaces.
    void RequireRoom(const SourceLocation& origin) const;
    bool finalized_ = false;
};

}  // namespace wavelux
