#include "render/camera_rays.h"

#include <cmath>
#include <numbers>

namespace wavelux {

CameraRays::CameraRays(const Camera& c)
    : eye_(c.eye), near_(c.near_clip), width_(c.width), height_(c.height) {
    forward_ = Normalize(c.target - c.eye);
    right_ = Normalize(Cross(forward_, c.up));
    up_ = Cross(right_, forward_);
    tan_half_ = std::tan(0.5 * c.fov_deg * std::numbers::pi / 180.0);
    aspect_ = double(c.width) / double(c.height);
}

Vec3 CameraRays::Direction(double px, double py) const {
    const double x = (2.0 * px / width_ - 1.0) * tan_half_ * aspect_;
    const double y = (1.0 - 2.0 * py / height_) * tan_half_;
    return forward_ + right_ * x + up_ * y;
}

}  // namespace wavelux
