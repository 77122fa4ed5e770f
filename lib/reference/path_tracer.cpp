#include "reference/path_tracer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "bsdf/brdf.h"
#include "bsdf/energy.h"
#include "render/camera_rays.h"
#include "render/display.h"
#include "render/pixel_loop.h"
#include "scene/scene.h"
#include "util/check.h"
#include "util/error.h"
#include "util/interrupter.h"
#include "util/log.h"
#include "util/math.h"
#include "util/rng.h"
#include "util/stats.h"
#include "visibility/visibility.h"

namespace wavelux {
namespace {

StatCounter g_paths("Reference/camera paths");
StatCounter g_bounces("Reference/bounces");
StatCounter g_shadow_rays("Reference/shadow rays");
StatCounter g_roulette("Reference/paths ended by roulette");

// a² / (a² + b²): the weight of the strategy with density a when b is the other one.
inline double PowerHeuristic(double a, double b) {
    const double a2 = a * a, b2 = b * b;
    return a2 + b2 > 0 ? a2 / (a2 + b2) : 0.0;
}

// Direction about the unit normal n with density cosθ/π (Malley: uniform disc, projected up).
inline Vec3 SampleCosine(const Vec3& n, double u1, double u2) {
    const double r = std::sqrt(u1);
    const double phi = 2.0 * std::numbers::pi * u2;
    const double z = std::sqrt(std::max(0.0, 1.0 - u1));
    Vec3 t, b;
    OrthonormalBasis(n, t, b);
    return t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + n * z;
}

// Emitter selection proportional to power A·L_e (L_e averaged over the channels).
class LightSampler {
  public:
    explicit LightSampler(const Scene& scene) : area_pdf_(scene.surfaces.size(), 0.0) {
        std::vector<double> power;
        for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
            const Surface& s = scene.surfaces[i];
            const double le = scene.materials[s.material].emission.Average();
            if (le > 0 && s.area > 0) {
                lights_.push_back(i);
                power.push_back(s.area * le);
            }
        }
        double total = 0;
        for (double p : power) total += p;
        if (!(total > 0)) {
            lights_.clear();
            return;
        }
        double running = 0;
        for (std::size_t k = 0; k < lights_.size(); ++k) {
            running += power[k];
            cdf_.push_back(running / total);
            area_pdf_[lights_[k]] = power[k] / total / scene.surfaces[lights_[k]].area;
        }
        cdf_.back() = 1.0;
    }

    bool empty() const { return lights_.empty(); }
    std::size_t size() const { return lights_.size(); }
    // The emitter surface for a uniform number u in [0, 1).
    std::uint32_t Pick(double u) const {
        const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
        const std::size_t k =
            std::min<std::size_t>(std::size_t(it - cdf_.begin()), lights_.size() - 1);
        return lights_[k];
    }
    // Density per unit area of a light sample landing at a point of `surface` (0 for non-lights).
    double AreaPdf(std::uint32_t surface) const { return area_pdf_[surface]; }

  private:
    std::vector<std::uint32_t> lights_;
    std::vector<double> cdf_;
    std::vector<double> area_pdf_;
};

struct TileCounts {
    std::int64_t paths = 0, bounces = 0, shadow_rays = 0, roulette = 0;
};

class PathTracer {
  public:
    PathTracer(const Scene& scene, const Visibility& visibility, const ReferenceSettings& settings)
        : scene_(scene), visibility_(visibility), settings_(settings), lights_(scene) {
        tmin_ = SurfaceRayOffset(scene);
        // Back copies of two-sided surfaces carry their own (flipped) normal, so each surface
        // gets its own frame.
        brdfs_.reserve(scene.surfaces.size());
        frames_.reserve(scene.surfaces.size());
        for (const Surface& surf : scene.surfaces) {
            const Material& m = scene.materials[surf.material];
            brdfs_.push_back(Brdf::FromMaterial(m));
            frames_.push_back(ShadingFrame(surf.normal, m));
        }
    }

    const LightSampler& lights() const { return lights_; }

    // Radiance arriving at the eye along `dir` (one path sample).
    Rgb Trace(const Vec3& eye, const Vec3& dir, Rng& rng, TileCounts& counts) const {
        ++counts.paths;
        Rgb radiance;
        std::uint32_t s = 0;
        Vec3 y;
        if (!ResolveVisibleSurface(scene_, visibility_, eye, dir, &s, &y)) return radiance;
        // The camera sees emission directly; no other strategy can produce this term.
        radiance += Emission(s);
        Rgb beta(1.0f);      // path throughput
        Vec3 ray_dir = dir;  // direction in which the path arrived at y
        for (int bounce = 1;; ++bounce) {
            const Surface& surf = scene_.surfaces[s];
            const Brdf& brdf = brdfs_[s];
            if (brdf.diffuse().IsBlack() && brdf.glossy().IsBlack()) break;
            const bool diffuse = brdf.IsDiffuse();
            // Shading uses the interpolated normal (and its frame); which side a direction
            // leaves on is decided by the geometric one, ng.
            const Vec3& ng = surf.normal;
            const bool smooth = surf.shading_normals >= 0;
            const Vec3 n = smooth ? scene_.ShadingNormalAt(s, y) : ng;
            const Frame frame =
                smooth ? ShadingFrame(n, scene_.materials[surf.material]) : frames_[s];
            // Unit direction back towards the previous vertex, local frame (glossy BRDFs only).
            const Vec3 wo = diffuse ? Vec3{0, 0, 1} : frame.ToLocal(-ray_dir);

            // Next-event estimation: one point on one emitter.
            if (!lights_.empty()) {
                const std::uint32_t e = lights_.Pick(rng.Uniform());
                const double u1 = rng.Uniform(), u2 = rng.Uniform();
                if (e != s && std::int32_t(e) != surf.twin) {
                    const Surface& light = scene_.surfaces[e];
                    const Vec3 x = light.shape.Sample(u1, u2);
                    const Vec3 w = x - y;
                    const double d2 = Dot(w, w);
                    if (d2 > 0) {
                        const Vec3 wi = w / std::sqrt(d2);
                        const double cos_y = Dot(n, wi);
                        const double cos_x = -Dot(light.normal, wi);
                        if (cos_y > 0 && cos_x > 0 && Dot(ng, wi) > 0) {
                            // f = f_scale · c: ρ · 1/π for Lambert, Evaluate() · 1 otherwise.
                            Rgb c = brdf.diffuse();
                            double f_scale = kInvPi, p_bsdf = cos_y * kInvPi;
                            if (!diffuse) {
                                const Vec3 wi_local = frame.ToLocal(wi);
                                c = brdf.Evaluate(wi_local, wo);
                                f_scale = 1.0;
                                p_bsdf = brdf.Pdf(wo, wi_local);
                            }
                            if (!c.IsBlack()) {
                                ++counts.shadow_rays;
                                if (visibility_.Visible(y, x)) {
                                    const double p_light = lights_.AreaPdf(e) * d2 / cos_x;
                                    const double weight = PowerHeuristic(p_light, p_bsdf);
                                    // f · L_e · cosθ_y / p_light, MIS-weighted.
                                    const double scale = f_scale * cos_y / p_light * weight;
                                    radiance += beta * c * Emission(e) * float(scale);
                                }
                            }
                        }
                    }
                }
            }

            // Continue the path. Lambert: cosine sampling, f·cos/pdf = ρ. Otherwise the lobe
            // mixture of Brdf::Sample, weight f·cos/pdf.
            Vec3 wi;
            double p_bsdf = 0;
            if (diffuse) {
                wi = SampleCosine(n, rng.Uniform(), rng.Uniform());
                const double cos_y = Dot(n, wi);
                if (!(cos_y > 0) || !(Dot(ng, wi) > 0)) break;
                p_bsdf = cos_y * kInvPi;
                beta = beta * brdf.diffuse();
            } else {
                const double u1 = rng.Uniform(), u2 = rng.Uniform(), u_lobe = rng.Uniform();
                const BrdfSample bs = brdf.Sample(wo, u1, u2, u_lobe);
                if (!bs.Valid()) break;
                wi = Normalize(frame.FromLocal(bs.wi));
                if (!(Dot(ng, wi) > 0)) break;
                p_bsdf = bs.pdf;
                beta = beta * bs.f * float(bs.wi.z / bs.pdf);
            }
            ++counts.bounces;
            std::uint32_t next = 0;
            Vec3 hit_point;
            double distance = 0;
            if (!TraceFromSurface(scene_, visibility_, y, wi, s, tmin_, &next, &hit_point,
                                  &distance))
                break;
            const Rgb& le = Emission(next);
            if (!le.IsBlack()) {
                double weight = 1.0;
                const double area_pdf = lights_.AreaPdf(next);
                if (area_pdf > 0) {
                    const double cos_x = std::max(1e-12, -Dot(scene_.surfaces[next].normal, wi));
                    weight = PowerHeuristic(p_bsdf, area_pdf * distance * distance / cos_x);
                }
                radiance += beta * le * float(weight);
            }
            if (bounce >= settings_.max_depth) break;
            if (bounce >= settings_.rr_depth) {
                const double survive = std::min(1.0, double(beta.Max()));
                if (!(survive > 0) || rng.Uniform() >= survive) {
                    ++counts.roulette;
                    break;
                }
                beta = beta / float(survive);
            }
            s = next;
            y = hit_point;
            ray_dir = wi;
        }
        return radiance;
    }

  private:
    const Rgb& Emission(std::uint32_t s) const {
        return scene_.materials[scene_.surfaces[s].material].emission;
    }

    const Scene& scene_;
    const Visibility& visibility_;
    ReferenceSettings settings_;
    LightSampler lights_;
    std::vector<Brdf> brdfs_;    // per surface
    std::vector<Frame> frames_;  // per surface: ShadingFrame of its normal and material
    double tmin_ = 0;
};

void ValidateSettings(const Camera& camera, const ReferenceSettings& s) {
    if (s.spp < 1)
        throw SettingsError(fmt::format("reference: spp must be at least 1 (got {})", s.spp));
    if (s.max_depth < 1)
        throw SettingsError(
            fmt::format("reference: max depth must be at least 1 (got {})", s.max_depth));
    if (s.rr_depth < 0)
        throw SettingsError(
            fmt::format("reference: Russian roulette depth must be >= 0 (got {})", s.rr_depth));
    if (camera.width < 1 || camera.height < 1 || camera.width > 65536 || camera.height > 65536)
        throw SettingsError(
            fmt::format("reference: invalid image size {}x{}", camera.width, camera.height));
}

}  // namespace

Image RenderReference(const Scene& scene, const Visibility& visibility, const Camera& camera,
                      const ReferenceSettings& settings, Interrupter* interrupter) {
    return RenderReference(scene, visibility, camera, settings, interrupter, nullptr);
}

Image RenderReference(const Scene& scene, const Visibility& visibility, const Camera& camera,
                      const ReferenceSettings& settings, Interrupter* interrupter,
                      Image* standard_error) {
    WAVELUX_CHECK(scene.finalized());
    ValidateSettings(camera, settings);
    CheckEnergyConservation(scene);
    const PathTracer tracer(scene, visibility, settings);
    if (tracer.lights().empty())
        Log::Warning("reference: the scene has no emitters; the image will be black");
    const CameraRays rays(camera);
    const int width = camera.width, height = camera.height;
    Image image(width, height);
    if (standard_error) *standard_error = Image(width, height);

    const PixelStrata strata(settings.spp);
    const int spp = strata.size();
    ForEachPixel<TileCounts>(
        width, height, settings.seed, 0x70617468ULL, "Reference", interrupter,
        [&](int px, int py, Rng& rng, TileCounts& counts) {
            double sum[3] = {0, 0, 0}, sum_sq[3] = {0, 0, 0};
            strata.ForEach(rng, [&](int, const Vec2& offset) {
                const Vec3 view = rays.Direction(px + offset.x, py + offset.y);
                const Rgb l = tracer.Trace(rays.Origin(view), Normalize(view), rng, counts);
                for (int ch = 0; ch < 3; ++ch) {
                    sum[ch] += l[ch];
                    sum_sq[ch] += double(l[ch]) * l[ch];
                }
            });
            Rgb mean, error;
            for (int ch = 0; ch < 3; ++ch) {
                const double m = sum[ch] / spp;
                mean[ch] = float(m);
                if (spp > 1) {
                    const double var = std::max(0.0, (sum_sq[ch] - sum[ch] * m) / (spp - 1));
                    error[ch] = float(std::sqrt(var / spp));
                }
            }
            image.at(px, py) = mean;
            if (standard_error) standard_error->at(px, py) = error;
        },
        [](const TileCounts& counts) {
            g_paths += counts.paths;
            g_bounces += counts.bounces;
            g_shadow_rays += counts.shadow_rays;
            g_roulette += counts.roulette;
        });
    return image;
}

}  // namespace wavelux
