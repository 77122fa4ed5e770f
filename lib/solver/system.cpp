#include "solver/system.h"

#include <algorithm>
#include <numbers>

#include "scene/scene.h"
#include "util/check.h"
#include "util/error.h"

namespace wavelux {

RadiositySystem::RadiositySystem(const Scene& scene, std::unique_ptr<Basis> basis)
    : scene_(&scene), basis_(std::move(basis)), hierarchy_(scene) {
    solution_.basis_size = basis_->size();
    rho_.reserve(scene.surfaces.size());
    emitted_.reserve(scene.surfaces.size());
    for (const Surface& s : scene.surfaces) {
        const Material& m = scene.materials[s.material];
        rho_.push_back(m.diffuse);
        emitted_.push_back(m.emission * float(std::numbers::pi));
        max_emitted_ = std::max(max_emitted_, emitted_.back().Max());
        emitted_power_ += s.area * double(emitted_.back().Max());
        total_area_ += s.area;
    }
    ResetToEmission();
}

RadiositySystem::~RadiositySystem() = default;

void RadiositySystem::AttachExtension(std::unique_ptr<TransportExtension> extension) {
    WAVELUX_CHECK(extension != nullptr);
    if (extension->OwnsModuleNodes() && NodeExtension())
        throw SettingsError("only one extension may own module nodes (" +
                            std::string(NodeExtension()->name()) + " is attached)");
    for (const auto& e : extensions_)
        if (e->link_kind() == extension->link_kind())
            throw SettingsError(std::string(extension->name()) + " and " + std::string(e->name()) +
                                " both claim " + ToString(e->link_kind()) + " links");
    directional_ = directional_ || extension->HasDirectionalRadiance();
    extensions_.push_back(std::move(extension));
    links_.Assign({}, {}, hierarchy_.size());
    SyncSolutionSize();
    PullExtensions();
}

double TransportExtension::LinkCoupling(const RadiositySystem& system,
                                        std::size_t link_index) const {
    const Link& l = system.links().links()[link_index];
    return system.links().Block(l, 1)[0];
}

TransportExtension* RadiositySystem::ExtensionFor(LinkKind kind) const {
    if (kind == LinkKind::ClusterSelf) kind = LinkKind::Cluster;
    for (const auto& e : extensions_)
        if (e->link_kind() == kind) return e.get();
    return nullptr;
}

TransportExtension* RadiositySystem::NodeExtension() const {
    for (const auto& e : extensions_)
        if (e->OwnsModuleNodes()) return e.get();
    return nullptr;
}

const TransportExtension* RadiositySystem::Claimant(NodeId receiver, NodeId source) const {
    for (const auto& e : extensions_)
        if (e->ClaimsElementLink(*this, receiver, source)) return e.get();
    return nullptr;
}

void RadiositySystem::BeginGather() {
    for (const auto& e : extensions_) e->BeginGather(*this);
}

double RadiositySystem::PullExtensions() {
    // Later extensions refine the surfaces' own data (directional radiance) that an earlier
    // node module aggregates into its clusters, so they pull first.
    double change = 0;
    for (auto it = extensions_.rbegin(); it != extensions_.rend(); ++it)
        change = std::max(change, (*it)->Pull(*this));
    return change;
}

std::size_t RadiositySystem::RefineExtensions(double eps, ErrorNorm norm,
                                              const ImportanceOracle* importance) {
    std::size_t added = 0;
    for (const auto& e : extensions_)
        added += e->RefineRepresentation(*this, eps, norm, importance);
    return added;
}

void RadiositySystem::ReceivedIrradiance(std::uint32_t surface, std::span<float> down) const {
    std::fill(down.begin(), down.end(), 0.0f);
    thread_local std::vector<float> part;
    part.resize(down.size());
    for (const auto& e : extensions_) {
        e->ReceivedIrradiance(*this, surface, part);
        for (std::size_t k = 0; k < down.size(); ++k) down[k] += part[k];
    }
}

Rgb RadiositySystem::OutgoingRadiance(NodeId node, const Vec3& direction) const {
    if (!directional_) return {};
    Rgb sum;
    for (const auto& e : extensions_) sum += e->OutgoingRadiance(*this, node, direction);
    return sum;
}

float RadiositySystem::MaxOutgoingRadiance(NodeId node) const {
    if (!directional_) return 0;
    float sum = 0;
    for (const auto& e : extensions_) sum += e->MaxOutgoingRadiance(*this, node);
    return sum;
}

Rgb RadiositySystem::DirectionalIntensity(NodeId node, const Vec3& direction) const {
    if (!directional_) return {};
    Rgb sum;
    for (const auto& e : extensions_) sum += e->DirectionalIntensity(*this, node, direction);
    return sum;
}

double RadiositySystem::DirectionalReflectance(NodeId node, double angular_size) const {
    if (!directional_) return 0;
    double sum = 0;
    for (const auto& e : extensions_) sum += e->DirectionalReflectance(*this, node, angular_size);
    return sum;
}

double RadiositySystem::LinkBrightness(NodeId receiver, NodeId source) const {
    Rgb rho = Reflectance(hierarchy_.Surface(receiver));
    Rgb bs = solution_.Average(source);
    if (directional_) {
        Vec3 toward_receiver;  // centroid to centroid, as the links' transfer records take it
        bool direction_known = false;
        for (const auto& e : extensions_) {
            rho += e->DirectionalAlbedo(*this, receiver);
            if (!(e->MaxOutgoingRadiance(*this, source) > 0)) continue;  // none to look up
            if (!direction_known) {
                toward_receiver = Normalize(hierarchy_.shape(receiver).ToPolygon().Centroid() -
                                            hierarchy_.shape(source).ToPolygon().Centroid());
                direction_known = true;
            }
            bs += e->OutgoingRadiance(*this, source, toward_receiver) * float(std::numbers::pi);
        }
    }
    double worst = 0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, double(rho[c]) * std::max(0.0f, bs[c]));
    return worst;
}

void RadiositySystem::ReceiveDirectional(NodeId element, const Vec3& toward_source,
                                         const Rgb& irradiance) const {
    if (!directional_) return;
    for (const auto& e : extensions_)
        e->ReceiveDirectional(*this, element, toward_source, irradiance);
}

void RadiositySystem::DirectionalIrradiance(std::uint32_t surface,
                                            std::vector<IncomingIrradiance>& out) const {
    out.clear();
    if (!directional_) return;
    for (const auto& e : extensions_) e->DirectionalIrradiance(*this, surface, out);
}

void RadiositySystem::ResetToEmission() {
    solution_.B.assign(hierarchy_.size() * std::size_t(solution_.stride()), 0.0f);
    solution_.E.assign(hierarchy_.size() * std::size_t(solution_.stride()), 0.0f);
    for (NodeId n = 0; n < hierarchy_.size(); ++n) {
        if (!hierarchy_.IsElement(n)) continue;
        const Rgb& e = emitted_[hierarchy_.Surface(n)];
        for (int c = 0; c < 3; ++c) solution_.Bc(n, c)[0] = e[c];
    }
    for (const auto& e : extensions_) e->ResetToEmission(*this);
    PullExtensions();
}

void RadiositySystem::SyncSolutionSize() {
    const std::size_t old_nodes = solution_.B.size() / std::size_t(solution_.stride());
    if (old_nodes >= hierarchy_.size()) return;
    solution_.Resize(hierarchy_.size());
    // Children are created after their parents, so one pass in id order suffices.
    for (NodeId n = NodeId(old_nodes); n < hierarchy_.size(); ++n) {
        const Node& node = hierarchy_.node(n);
        // Surface roots below module nodes (clusters) keep their own coefficients.
        if (node.kind != NodeKind::Element || node.parent == kNoNode ||
            !hierarchy_.IsElement(node.parent))
            continue;
        const auto siblings = hierarchy_.Children(node.parent);
        const int child = int(std::find(siblings.begin(), siblings.end(), n) - siblings.begin());
        const int count = hierarchy_.shape(n).count;
        for (int c = 0; c < 3; ++c) {
            basis_->Push(count, child, solution_.Bc(node.parent, c), solution_.Bc(n, c));
        }
    }
}

std::size_t RadiositySystem::BytesPerLink() const {
    // The largest of the basis block and the extensions' records (a conservative bound when
    // module links, e.g. clusters with 10-float records, are a share of all links).
    std::size_t floats = std::size_t(basis_->size() * basis_->size());
    for (const auto& e : extensions_) floats = std::max(floats, e->RecordSize());
    return sizeof(Link) + sizeof(float) * floats;
}

}  // namespace wavelux
