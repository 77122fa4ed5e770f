#pragma once
// RadiositySystem: everything a solve works on — the scene, its node hierarchy, the basis, the
// links, the coefficients on every node, and the modules attached to it (system/module.h).
// Refiner, oracles, Gather and PushPull all take it. A link's transport comes from the table
// indexed by its LinkKind (transport()): the core's element transport for LinkKind::Surface,
// a module's for its own kinds.

#include <array>
#include <memory>
#include <span>
#include <vector>

#include "basis/basis.h"
#include "hierarchy/hierarchy.h"
#include "link/link.h"
#include "system/element_transport.h"
#include "system/module.h"
#include "system/solution.h"
#include "util/rgb.h"

namespace wavelux {

struct Scene;
class NodeModule;
class DirectionalRadiance;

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

    // The largest record of any transport, in floats, and the link memory per link in bytes
    // at most (Link plus that record).
    std::size_t MaxRecordSize() const;
    std::size_t BytesPerLink() const;

    // --- modules ------------------------------------------------------------------------
    // Attaches a module after the others and drops all links. Throws SettingsError when its
    // link kind is taken, or when it adds a second node module or directional radiance.
    void Attach(std::unique_ptr<Module> module);
    std::span<const std::unique_ptr<Module>> modules() const { return modules_; }
    bool HasModules() const { return !modules_.empty(); }
    // The transport of links of `kind` (the core's element transport for LinkKind::Surface).
    const LinkTransport& transport(LinkKind kind) const { return *transports_[int(kind)]; }
    bool HasTransport(LinkKind kind) const { return transports_[int(kind)] != nullptr; }
    const ElementTransport& element_transport() const { return element_transport_; }
    // The kind a link receiver ← source gets: the node module's for a pair with a module
    // node, a claiming transport's for an element pair it claims, LinkKind::Surface otherwise.
    LinkKind KindOf(NodeId receiver, NodeId source) const;
    // The node module (clusters) and the directional radiance (glossy surfaces), or null.
    const NodeModule* node_module() const { return node_module_; }
    const DirectionalRadiance* directional() const { return directional_; }

    // The lifecycle hooks of every module (system/module.h), in attachment order; Pull in
    // reverse, since later modules refine the surfaces' own data (directional radiance) that
    // an earlier node module aggregates.
    void BeginGather();
    double PullModules();
    std::size_t RefineModules(double eps, ErrorNorm norm, const ImportanceWeights* importance);
    // What the node module above input surface `surface` passes down to it (zero without one).
    void ReceivedIrradiance(std::uint32_t surface, std::span<float> down) const;
    // What the element oracles weigh a link's transfer error by: the largest channel of
    // ρ_r · B_s, where directional radiance adds to ρ_r what the receiver reflects into its
    // directional radiance (DirectionalAlbedo()) and to B_s the radiance the source sends
    // toward the receiver beyond B/π, as a radiosity (π · OutgoingRadiance()). Without it,
    // ρ_d B_s.
    double LinkBrightness(NodeId receiver, NodeId source) const;

  private:
    const Scene* scene_;
    std::unique_ptr<Basis> basis_;
    Hierarchy hierarchy_;
    LinkStore links_;
    Solution solution_;
    ElementTransport element_transport_;
    std::vector<std::unique_ptr<Module>> modules_;
    std::array<const LinkTransport*, kLinkKindCount> transports_{};
    std::vector<const LinkTransport*> claimants_;  // transports claiming element pairs
    const NodeModule* node_module_ = nullptr;
    const DirectionalRadiance* directional_ = nullptr;
    std::vector<Rgb> rho_, emitted_;
    float max_emitted_ = 0;
    double emitted_power_ = 0, total_area_ = 0;
};

}  // namespace wavelux
