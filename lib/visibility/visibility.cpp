#include "visibility/visibility.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "scene/scene.h"
#include "util/error.h"
#include "util/log.h"
#include "util/stats.h"
#include "util/timer.h"

namespace wavelux {
namespace {

StatCounter g_occlusion_rays("Visibility/occlusion rays");
StatCounter g_closest_rays("Visibility/closest-hit rays");

// Embree wants denormals flushed to zero on every thread that traces.
inline void EnableFlushToZero() {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

void ErrorCallback(void*, RTCError code, const char* str) {
    Log::Error("embree error {}: {}", int(code), str ? str : "");
}

}  // namespace

struct Visibility::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<std::uint32_t> prim_to_surface;
    double abs_epsilon = 0;

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
};

Visibility::Visibility(const Scene& scene) : impl_(std::make_unique<Impl>()) {
    Timer timer;
    EnableFlushToZero();
    impl_->device = rtcNewDevice("verbose=0");
    if (!impl_->device) throw Error("cannot create an Embree device");
    rtcSetDeviceErrorFunction(impl_->device, ErrorCallback, nullptr);
    impl_->scene = rtcNewScene(impl_->device);
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);

    // Quads only: a triangle is a quad whose last vertex repeats the third, and a flatland
    // segment a → b becomes the tall quad (a − Z, b − Z, b + Z, a + Z) extruded along z. Flatland
    // rays join points of segments, so they stay in z = 0 (direction z exactly 0) and meet the
    // extruded quads exactly where they cross the segments; Z (10× the scene's diagonal) only
    // keeps the quads well away from the rays' ends in z.
    const Bounds3 scene_bounds = scene.Bounds();
    const double extrude =
        scene_bounds.Empty() ? 1.0 : 10.0 * std::max(1.0, Length(scene_bounds.Diagonal()));
    std::vector<std::uint32_t> prims;
    for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i)
        if (!scene.surfaces[i].back_side) prims.push_back(i);
    impl_->prim_to_surface = prims;
    if (!prims.empty()) {
        RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_QUAD);
        auto* verts = static_cast<float*>(
            rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                    3 * sizeof(float), 4 * prims.size()));
        auto* quads = static_cast<std::uint32_t*>(
            rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4,
                                    4 * sizeof(std::uint32_t), prims.size()));
        for (std::size_t k = 0; k < prims.size(); ++k) {
            const Polygon& p = scene.surfaces[prims[k]].shape;
            for (int c = 0; c < 4; ++c) {
                Vec3 v = p.v[std::min(c, p.count - 1)];
                if (p.count == 2) {
                    v = p.v[c == 1 || c == 2 ? 1 : 0];
                    v.z += c < 2 ? -extrude : extrude;
                }
                verts[3 * (4 * k + c) + 0] = float(v.x);
                verts[3 * (4 * k + c) + 1] = float(v.y);
                verts[3 * (4 * k + c) + 2] = float(v.z);
                quads[4 * k + c] = std::uint32_t(4 * k + c);
            }
        }
        rtcCommitGeometry(geom);
        rtcAttachGeometry(impl_->scene, geom);
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(impl_->scene);
    const Bounds3 b = scene.Bounds();
    impl_->abs_epsilon = b.Empty() ? 1e-6 : 1e-6 * std::max(1e-30, Length(b.Diagonal()));
    build_seconds_ = timer.Seconds();
}

Visibility::~Visibility() = default;

namespace {
inline void FillSegmentRay(RTCRay& ray, const Vec3f& a, const Vec3f& b, double rel_eps,
                           double abs_eps) {
    const float dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z;
    const double len = std::sqrt(double(dx) * dx + double(dy) * dy + double(dz) * dz);
    const double eps = len > 0 ? std::max(rel_eps, abs_eps / len) : 0.5;
    ray.org_x = a.x;
    ray.org_y = a.y;
    ray.org_z = a.z;
    ray.dir_x = dx;
    ray.dir_y = dy;
    ray.dir_z = dz;
    ray.tnear = float(eps);
    ray.tfar = float(1.0 - eps);
    ray.time = 0;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
}
}  // namespace

bool Visibility::Visible(const Vec3& a, const Vec3& b) const {
    Segment s{Vec3f(a), Vec3f(b)};
    std::uint8_t v = 0;
    VisibleBatch({&s, 1}, {&v, 1});
    return v != 0;
}

void Visibility::VisibleBatch(std::span<const Segment> segments,
                              std::span<std::uint8_t> visible) const {
    EnableFlushToZero();
    constexpr std::size_t kChunk = 64;
    RTCRay rays[kChunk];
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (std::size_t start = 0; start < segments.size(); start += kChunk) {
        const std::size_t n = std::min(kChunk, segments.size() - start);
        for (std::size_t i = 0; i < n; ++i) {
            FillSegmentRay(rays[i], segments[start + i].a, segments[start + i].b, segment_epsilon_,
                           impl_->abs_epsilon);
            if (!(rays[i].tnear < rays[i].tfar)) rays[i].tfar = rays[i].tnear;  // empty segment
        }
        rtcOccluded1M(impl_->scene, &context, rays, unsigned(n), sizeof(RTCRay));
        // Embree sets tfar to -inf for occluded rays.
        for (std::size_t i = 0; i < n; ++i) visible[start + i] = rays[i].tfar >= 0 ? 1 : 0;
    }
    g_occlusion_rays += std::int64_t(segments.size());
}

RayHit Visibility::Intersect(const Vec3& origin, const Vec3& dir, double tmin, double tmax) const {
    EnableFlushToZero();
    const double len = Length(dir);
    RayHit out;
    if (!(len > 0)) return out;
    const Vec3 d = dir / len;
    RTCRayHit rh;
    rh.ray.org_x = float(origin.x);
    rh.ray.org_y = float(origin.y);
    rh.ray.org_z = float(origin.z);
    rh.ray.dir_x = float(d.x);
    rh.ray.dir_y = float(d.y);
    rh.ray.dir_z = float(d.z);
    rh.ray.tnear = float(tmin);
    rh.ray.tfar = float(std::min(tmax, 3.0e38));
    rh.ray.time = 0;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect1(impl_->scene, &context, &rh);
    ++g_closest_rays;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
    out.hit = true;
    out.t = rh.ray.tfar;
    out.surface = impl_->prim_to_surface[rh.hit.primID];
    out.point = origin + d * out.t;
    return out;
}

}  // namespace wavelux
