#pragma once
// Pinhole camera rays (DESIGN.md §5): image right = normalize(forward × up), (0,0) top-left,
// vertical field of view, square pixels.

#include "geometry/vec.h"
#include "scene/scene.h"

namespace wavelux {

class CameraRays {
  public:
    explicit CameraRays(const Camera& camera);
    // Direction (not normalized) through image position (px, py) in pixels, (0,0) top-left;
    // its component along the view axis is 1.
    Vec3 Direction(double px, double py) const;
    // Where the ray along Direction() `direction` starts: on the camera's near clip plane.
    Vec3 Origin(const Vec3& direction) const { return eye_ + direction * near_; }
    const Vec3& eye() const { return eye_; }
    int width() const { return width_; }
    int height() const { return height_; }

  private:
    Vec3 eye_, forward_, right_, up_;
    double tan_half_ = 1, aspect_ = 1, near_ = 0;
    int width_ = 1, height_ = 1;
};

}  // namespace wavelux
