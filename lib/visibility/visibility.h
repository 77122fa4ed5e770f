#pragma once
// Ray queries over all input polygons (one Embree scene). Thread-safe: any number of TBB
// workers may query at once. Segment queries shorten the segment at both ends by a relative
// epsilon so a ray never hits the surfaces its end points lie on.

#include <cstdint>
#include <memory>
#include <span>

#include "geometry/vec.h"

namespace wavelux {

struct Scene;

struct Segment {
    Vec3f a, b;
};

struct RayHit {
    bool hit = false;
    double t = 0;               // distance along the (unit) direction
    std::uint32_t surface = 0;  // index into Scene::surfaces (front copy of two-sided ones)
    Vec3 point;
};

class Visibility {
  public:
    explicit Visibility(const Scene& scene);
    ~Visibility();
    Visibility(const Visibility&) = delete;
    Visibility& operator=(const Visibility&) = delete;

    // True when nothing blocks the open segment (a, b).
    bool Visible(const Vec3& a, const Vec3& b) const;
    // visible[i] = 1 when segments[i] is unblocked; uses Embree ray streams.
    void VisibleBatch(std::span<const Segment> segments, std::span<std::uint8_t> visible) const;
    // Closest hit along origin + t·dir (dir need not be normalized), t in (tmin, tmax).
    RayHit Intersect(const Vec3& origin, const Vec3& dir, double tmin = 0,
                     double tmax = 1e300) const;

    // Relative epsilon applied at both segment ends.
    double segment_epsilon() const { return segment_epsilon_; }
    // Build time of the BVH in seconds.
    double build_seconds() const { return build_seconds_; }

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    double segment_epsilon_ = 1e-4;
    double build_seconds_ = 0;
};

}  // namespace wavelux
