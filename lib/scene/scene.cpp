#include "scene/scene.h"

#include <ostream>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <new>
#include <stdexcept>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "geometry/triangulate.h"
#include "util/check.h"
#include "util/log.h"
#include "util/utf8.h"

namespace wavelux {
namespace {

// A quad stays one surface only when it is planar and strictly convex. Measured models are
// rarely exactly planar (the Cornell box's walls deviate by ~0.4% of their size), so quads
// within this relative tolerance are projected onto their mean plane; others are split.
constexpr double kPlanarityTolerance = 5e-3;

Polygon ProjectToPlane(const Polygon& q) {
    const Vec3 n = q.Normal();
    const Vec3 c = (q.v[0] + q.v[1] + q.v[2] + q.v[3]) * 0.25;
    Polygon out = q;
    for (int i = 0; i < 4; ++i) out.v[i] = q.v[i] - n * Dot(q.v[i] - c, n);
    return out;
}

bool IsConvexQuad(const Polygon& q) {
    const Vec3 n = q.AreaVector();
    for (int i = 0; i < 4; ++i) {
        const Vec3 e0 = q.v[(i + 1) % 4] - q.v[i];
        const Vec3 e1 = q.v[(i + 2) % 4] - q.v[(i + 1) % 4];
        if (Dot(Cross(e0, e1), n) <= 0) return false;
    }
    return true;
}

}  // namespace

std::uint32_t Scene::AddMaterial(Material m) {
    m.name = ValidUtf8(m.name);
    const std::int64_t existing = FindMaterial(m.name);
    if (existing >= 0) {
        materials[std::size_t(existing)] = std::move(m);
        return std::uint32_t(existing);
    }
    materials.push_back(std::move(m));
    return std::uint32_t(materials.size() - 1);
}

const std::string& SharedText::Empty() {
    static const std::string empty;
    return empty;
}

std::ostream& operator<<(std::ostream& os, const SharedText& text) {
    return os << text.str();
}

SharedText TextPool::Intern(std::string_view text) {
    if (text.empty()) return SharedText();
    if (last_ && *last_ == text) return SharedText(last_);
    last_ = &*texts_.emplace(text).first;
    return SharedText(last_);
}

std::int64_t Scene::FindMaterial(const std::string& name) const {
    const std::string valid = ValidUtf8(name);  // as AddMaterial stored it
    for (std::size_t i = 0; i < materials.size(); ++i)
        if (materials[i].name == valid) return std::int64_t(i);
    return -1;
}

void RequireSurfaces(const Scene& scene) {
    if (!scene.surfaces.empty()) return;
    throw SceneError({scene.source, 0, {}},
                     scene.warnings.empty()
                         ? "the scene has no surface: nothing to solve or render"
                         : "the scene has no surface left (see the warnings above): nothing to "
                           "solve or render");
}

void Scene::AddPolygon(const std::vector<Vec3>& vertices, std::uint32_t material,
                       const std::string& name, const SourceLocation& origin,
                       std::span<const Vec3> normals) {
    WAVELUX_CHECK(!finalized_);
    for (const Vec3& v : vertices) {
        if (!IsFinite(v)) {
            throw SceneError(
                origin, fmt::format("surface '{}' has a non-finite vertex ({}, {}, {})", name, v.x,
                                    v.y, v.z));
        }
    }
    if (flatland)
        throw SceneError(origin,
                         fmt::format("surface '{}': a flatland scene holds only segments", name));
    if (vertices.size() < 3) {
        throw SceneError(
            origin, fmt::format("surface '{}' has {} vertices; a polygon needs at least 3", name,
                                vertices.size()));
    }
    // Shading normals kept, normalized and turned to the front; empty when flat.
    WAVELUX_CHECK(normals.empty() || normals.size() == vertices.size());
    thread_local std::vector<Vec3> unit;
    unit.clear();
    if (!normals.empty()) {
        Vec3 mean{};
        for (const Vec3& n : normals) {
            if (!IsFinite(n))
                throw SceneError(origin, fmt::format("surface '{}' has a non-finite normal "
                                                     "({}, {}, {})",
                                                     name, n.x, n.y, n.z));
            const double len = Length(n);
            if (!(len > 0)) {
                unit.clear();
                break;
            }
            unit.push_back(n / len);
            mean += unit.back();
        }
        if (!unit.empty()) {
            Vec3 area{};  // Newell's area vector of the polygon
            for (std::size_t i = 0; i < vertices.size(); ++i)
                area += Cross(vertices[i], vertices[(i + 1) % vertices.size()]);
            if (Dot(mean, area) < 0)
                for (Vec3& n : unit) n = -n;
        }
    }
    // Stores the normals of vertices `at` of the polygon for the piece just added, unless they
    // all equal its geometric normal.
    auto shade = [&](std::initializer_list<std::size_t> at, const Polygon& shape) {
        if (unit.empty()) return;
        const Vec3 ng = shape.Normal();
        bool flat = true;
        VertexNormals vn;
        int k = 0;
        for (std::size_t i : at) {
            vn.n[k++] = unit[i];
            flat = flat && Dot(unit[i], ng) > 1 - 1e-12;
        }
        if (flat) return;
        surfaces.back().shading_normals = std::int32_t(shading_normals.size());
        shading_normals.push_back(vn);
    };
    auto add = [&](const Polygon& shape, const std::string& piece_name) -> bool {
        const double area = shape.Area();
        const double size =
            shape.Bounds().Diagonal().x + shape.Bounds().Diagonal().y + shape.Bounds().Diagonal().z;
        if (!std::isfinite(area) || !std::isfinite(size * size))
            throw SceneError(origin, fmt::format("surface '{}' is too large: its area overflows",
                                                 ValidUtf8(piece_name)));
        if (!(area > 1e-12 * size * size) || area <= 0) {
            warnings.push_back(fmt::format("{}: dropped degenerate (zero-area) surface '{}'",
                                           origin.ToString(), piece_name));
            return false;
        }
        RequireRoom(origin);
        Surface s;
        s.name = text->Intern(ValidUtf8(piece_name));
        s.shape = shape;
        s.material = material;
        s.origin = {text->Intern(origin.file), origin.line, text->Intern(origin.json_path)};
        surfaces.push_back(std::move(s));
        return true;
    };
    if (vertices.size() == 3) {
        const Polygon t = Polygon::Triangle(vertices[0], vertices[1], vertices[2]);
        if (add(t, name)) shade({0, 1, 2}, t);
        return;
    }
    if (vertices.size() == 4) {
        const Polygon q = Polygon::Quad(vertices[0], vertices[1], vertices[2], vertices[3]);
        if (q.NonPlanarity() <= kPlanarityTolerance && IsConvexQuad(q)) {
            const Polygon planar = q.NonPlanarity() > 0 ? ProjectToPlane(q) : q;
            if (add(planar, name)) shade({0, 1, 2, 3}, planar);
            return;
        }
    }
    const auto tris = Triangulate(vertices);
    if (tris.empty())
        warnings.push_back(fmt::format("{}: dropped degenerate (zero-area) surface '{}'",
                                       origin.ToString(), name));
    for (const auto& t : tris) {
        const Polygon piece = Polygon::Triangle(vertices[t[0]], vertices[t[1]], vertices[t[2]]);
        if (add(piece, name))
            shade({std::size_t(t[0]), std::size_t(t[1]), std::size_t(t[2])}, piece);
    }
}

Vec3 Scene::ShadingNormal(std::uint32_t s, const Vec2& uv) const {
    const Surface& surf = surfaces[s];
    if (surf.shading_normals < 0) return surf.normal;
    const Vec3* n = shading_normals[std::size_t(surf.shading_normals)].n;
    const double u = uv.x, w = uv.y;
    const Vec3 m = surf.shape.count == 3 ? n[0] * (1 - u - w) + n[1] * u + n[2] * w
                                         : n[0] * ((1 - u) * (1 - w)) + n[1] * (u * (1 - w)) +
                                               n[2] * (u * w) + n[3] * ((1 - u) * w);
    const double len = Length(m);
    // Grazing or back-facing interpolations would shade light from behind the surface.
    if (!(len > 0) || Dot(m, surf.normal) < 1e-3 * len) return surf.normal;
    return m / len;
}

Vec3 Scene::ShadingNormalAt(std::uint32_t s, const Vec3& p) const {
    const Surface& surf = surfaces[s];
    if (surf.shading_normals < 0) return surf.normal;
    return ShadingNormal(s, surf.shape.ParameterOf(p));
}

void Scene::RequireRoom(const SourceLocation& origin) const {
    if (surfaces.size() < max_surfaces) return;
    throw SceneError(origin, fmt::format("the scene would hold more than {} surfaces, the most a "
                                         "scene may have",
                                         max_surfaces));
}

void Scene::ReserveSurfaces(std::size_t more) {
    WAVELUX_CHECK(!finalized_);
    // Never reserve past the cap (with room for the back copies).
    more = std::min(more, 2 * max_surfaces);
    const std::size_t need = surfaces.size() + more;
    if (need <= surfaces.capacity()) return;
    try {
        surfaces.reserve(std::max(need, 2 * surfaces.capacity()));
    } catch (const std::bad_alloc&) {
        return;  // the estimate does not fit: let the list grow as it goes
    } catch (const std::length_error&) {
        return;
    }
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    // Filling hundreds of megabytes 4 KiB page by page is dominated by page faults (notably in
    // virtual machines); huge pages cut their number 512-fold. Advisory: errors are ignored.
    constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
    const auto begin = reinterpret_cast<std::uintptr_t>(surfaces.data());
    const std::uintptr_t end = begin + surfaces.capacity() * sizeof(Surface);
    const std::uintptr_t lo = (begin + kHuge - 1) & ~(kHuge - 1), hi = end & ~(kHuge - 1);
    if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#endif
}

void Scene::AddSegment(const Vec2& a, const Vec2& b, std::uint32_t material,
                       const std::string& name, const SourceLocation& origin) {
    WAVELUX_CHECK(!finalized_);
    if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y))
        throw SceneError(origin, fmt::format("segment '{}' has a non-finite end point", name));
    if (!flatland && !surfaces.empty())
        throw SceneError(origin,
                         fmt::format("segment '{}': the scene already holds polygons", name));
    const double length = std::hypot(b.x - a.x, b.y - a.y);
    const double size = std::max({std::abs(a.x), std::abs(a.y), std::abs(b.x), std::abs(b.y)});
    if (!(length > 1e-12 * std::max(size, 1e-300)))
        throw SceneError(origin, fmt::format("segment '{}' has zero length", name));
    RequireRoom(origin);
    flatland = true;
    Surface s;
    s.name = text->Intern(ValidUtf8(name));
    s.shape = Polygon::Segment({a.x, a.y, 0}, {b.x, b.y, 0});
    s.material = material;
    s.origin = {text->Intern(origin.file), origin.line, text->Intern(origin.json_path)};
    surfaces.push_back(std::move(s));
}

void Scene::Finalize() {
    WAVELUX_CHECK(!finalized_);
    for (const Material& m : materials) ValidateMaterial(m);
    const std::size_t n = surfaces.size();
    for (std::size_t i = 0; i < n; ++i) {
        Surface& s = surfaces[i];
        WAVELUX_CHECK(s.material < materials.size());
        s.area = s.shape.Area();
        s.normal = s.shape.Normal();
    }
    std::size_t two_sided = 0;
    for (std::size_t i = 0; i < n; ++i) two_sided += materials[surfaces[i].material].two_sided;
    ReserveSurfaces(two_sided);  // back copies are appended without reallocating
    for (std::size_t i = 0; i < n; ++i) {
        if (!materials[surfaces[i].material].two_sided) continue;
        Surface back = surfaces[i];
        // Reverse the winding so the back copy faces the other way; keep v0 first.
        const int c = back.shape.count;
        for (int k = 1; k <= (c - 1) / 2; ++k) std::swap(back.shape.v[k], back.shape.v[c - k]);
        if (c == 2) std::swap(back.shape.v[0], back.shape.v[1]);  // segments: b → a
        back.normal = back.shape.Normal();
        if (back.shading_normals >= 0) {  // the same permutation, turned to the back side
            const VertexNormals& front = shading_normals[std::size_t(back.shading_normals)];
            VertexNormals flipped;
            for (int k = 0; k < c; ++k) flipped.n[k] = -front.n[k];
            for (int k = 1; k <= (c - 1) / 2; ++k) std::swap(flipped.n[k], flipped.n[c - k]);
            back.shading_normals = std::int32_t(shading_normals.size());
            shading_normals.push_back(flipped);
        }
        back.back_side = true;
        back.twin = std::int32_t(i);
        back.name = surfaces[i].name;
        surfaces[i].twin = std::int32_t(surfaces.size());
        surfaces.push_back(std::move(back));
    }
    finalized_ = true;
}

double Scene::TotalArea() const {
    double a = 0;
    for (const Surface& s : surfaces) a += s.area;
    return a;
}

Bounds3 Scene::Bounds() const {
    Bounds3 b;
    for (const Surface& s : surfaces) b.Extend(s.shape.Bounds());
    return b;
}

SceneStats Scene::Stats() const {
    SceneStats st;
    st.surfaces = surfaces.size();
    st.materials = materials.size();
    for (const Surface& s : surfaces) {
        (s.shape.IsQuad() ? st.quads : s.shape.IsSegment() ? st.segments : st.triangles)++;
        if (materials[s.material].IsEmitter()) st.emitters++;
        if (s.back_side) st.two_sided++;
        st.total_area += s.area;
        st.bounds.Extend(s.shape.Bounds());
    }
    return st;
}

Camera WithImageSize(Camera camera, int width, int height) {
    if (width < 0 || height < 0) throw SettingsError("--width and --height must be positive");
    if (width > 0 && height > 0) {
        camera.width = width;
        camera.height = height;
    } else if (width > 0) {
        camera.height = std::max(1, int(std::lround(double(width) * camera.height / camera.width)));
        camera.width = width;
    } else if (height > 0) {
        camera.width = std::max(1, int(std::lround(double(height) * camera.width / camera.height)));
        camera.height = height;
    }
    return camera;
}

}  // namespace wavelux
