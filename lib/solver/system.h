#pragma once
// RadiositySystem: everything a solve works on — the scene, its node hierarchy, the basis, the
// links and the coefficients on every node. Refiner, oracles, Gather and PushPull all take
// it; modules (clustering, radiance) extend it through node kinds and link kinds.

#include <memory>
#include <span>
#include <vector>

#include "basis/basis.h"
#include "hierarchy/hierarchy.h"
#include "link/link.h"
#include "solver/transport_extension.h"
#include "util/rgb.h"

namespace wavelux {

struct Scene;

// Coefficients on every node: radiosity B and gathered irradiance E (as radiosity reaching
// the element before reflection, E = Σ K·B_source), basis-size coefficients per channel.
struct Solution {
    int basis_size = 1;
    std::vector<float> B, E;

    int stride() const { return 3 * basis_size; }
    void Resize(std::size_t nodes) {
        B.resize(nodes * std::size_t(stride()), 0.0f);
        E.resize(nodes * std::size_t(stride()), 0.0f);
    }
    std::span<float> Bc(NodeId n, int channel) {
        return {B.data() + std::size_t(n) * stride() + channel * basis_size,
                std::size_t(basis_size)};
    }
    std::span<const float> Bc(NodeId n, int channel) const {
        return {B.data() + std::size_t(n) * stride() + channel * basis_size,
                std::size_t(basis_size)};
    }
    std::span<float> Ec(NodeId n, int channel) {
        return {E.data() + std::size_t(n) * stride() + channel * basis_size,
                std::size_t(basis_size)};
    }
    std::span<const float> Ec(NodeId n, int channel) const {
        return {E.data() + std::size_t(n) * stride() + channel * basis_size,
                std::size_t(basis_size)};
    }
    // Average radiosity of a node (coefficient 0 of each channel).
    Rgb Average(NodeId n) const {
        const float* b = B.data() + std::size_t(n) * stride();
        return {b[0], b[basis_size], b[2 * basis_size]};
    }
};

class RadiositySystem {
  public:
    RadiositySystem(const Scene& scene, std::unique_ptr<Basis> basis);
    ~RadiositySystem();

    const Scene& scene() const { return *scene_; }
    Hierarchy& hierarchy() { return hierarchy_; }
    const Hierarchy& hierarchy() const { return hierarchy_; }
    const Basis& basis() const { return *basis_; }
    LinkStore& links() { return links_; }
    const LinkStore& links() const { return links_; }
    Solution& solution() { return solution_; }
    const Solution& solution() const { return solution_; }

    // Per input surface: diffuse reflectance ρ and emitted radiosity B_e = π L_e.
    const Rgb& Reflectance(std::uint32_t surface) const { return rho_[surface]; }
    const Rgb& EmittedRadiosity(std::uint32_t surface) const { return emitted_[surface]; }
    // Largest emitted radiosity channel over all surfaces (the BF oracle's norm).
    float MaxEmittedRadiosity() const { return max_emitted_; }
    // Total emitted power Σ A·B_e (largest channel per surface) and total surface area.
    double EmittedPower() const { return emitted_power_; }
    double TotalArea() const { return total_area_; }

    // Grows the coefficient arrays after the hierarchy gained nodes; new nodes start from
    // their parent's pushed radiosity so a re-refined solve continues where it was.
    void SyncSolutionSize();
    // Sets B to the emitted radiosity on every node and E to zero.
    void ResetToEmission();

    // Link memory per link in bytes, at most (Link plus the largest coupling block or module
    // record).
    std::size_t BytesPerLink() const;

    // Module extensions (clustering, radiance), in attachment order; attaching one adds it
    // after the others and drops all links. At most one may own module nodes (clusters);
    // each transports the links of its own kind.
    void AttachExtension(std::unique_ptr<TransportExtension> extension);
    const std::vector<std::unique_ptr<TransportExtension>>& extensions() const {
        return extensions_;
    }
    bool HasExtensions() const { return !extensions_.empty(); }
    // Whether an attached extension keeps directional radiance (glossy surfaces).
    bool HasDirectionalRadiance() const { return directional_; }
    // The extension whose links have `kind` (null for LinkKind::Surface or when none has).
    TransportExtension* ExtensionFor(LinkKind kind) const;
    // The extension owning the module nodes (links with a module node at either end go to
    // it), or null.
    TransportExtension* NodeExtension() const;
    // The extension claiming element link receiver ← source (ClaimsElementLink), or null.
    const TransportExtension* Claimant(NodeId receiver, NodeId source) const;

    // What the extensions add up to (each a sum over them; see TransportExtension).
    void BeginGather();
    double PullExtensions();
    // Every extension's RefineRepresentation(); the coefficients they added.
    std::size_t RefineExtensions(double eps, ErrorNorm norm, const ImportanceOracle* importance);
    void ReceivedIrradiance(std::uint32_t surface, std::span<float> down) const;
    Rgb OutgoingRadiance(NodeId node, const Vec3& direction) const;
    float MaxOutgoingRadiance(NodeId node) const;
    Rgb DirectionalIntensity(NodeId node, const Vec3& direction) const;
    double DirectionalReflectance(NodeId node, double angular_size) const;
    // What the element oracles weigh a link's transfer error by: the largest channel of
    // ρ_r · B_s, where directional extensions add to ρ_r what the receiver reflects into its
    // directional radiance (DirectionalAlbedo()) and to B_s the radiance the source sends
    // toward the receiver beyond B/π, as a radiosity (π · OutgoingRadiance()). Without them,
    // ρ_d B_s.
    double LinkBrightness(NodeId receiver, NodeId source) const;
    void ReceiveDirectional(NodeId element, const Vec3& toward_source, const Rgb& irradiance) const;
    void DirectionalIrradiance(std::uint32_t surface, std::vector<IncomingIrradiance>& out) const;

  private:
    const Scene* scene_;
    std::unique_ptr<Basis> basis_;
    Hierarchy hierarchy_;
    LinkStore links_;
    Solution solution_;
    std::vector<std::unique_ptr<TransportExtension>> extensions_;
    bool directional_ = false;  // some extension HasDirectionalRadiance()
    std::vector<Rgb> rho_, emitted_;
    float max_emitted_ = 0;
    double emitted_power_ = 0, total_area_ = 0;
};

}  // namespace wavelux
