#include "system/radiosity_system.h"

#include <algorithm>
#include <numbers>

#include "scene/scene.h"
#include "system/directional_radiance.h"
#include "system/node_module.h"
#include "util/check.h"
#include "util/error.h"

namespace wavelux {

RadiositySystem::RadiositySystem(const Scene& scene, std::unique_ptr<Basis> basis)
    : scene_(&scene),
      basis_(std::move(basis)),
      hierarchy_(scene),
      element_transport_(std::size_t(basis_->size() * basis_->size())) {
    transports_[int(LinkKind::Surface)] = &element_transport_;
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

void RadiositySystem::Attach(std::unique_ptr<Module> module) {
    WAVELUX_CHECK(module != nullptr);
    const std::string name(module->name());
    const LinkTransport* transport = module->link_transport();
    const NodeModule* nodes = module->node_module();
    if (nodes && node_module_)
        throw SettingsError("only one module may add nodes (" + name + " and another)");
    if (module->directional_radiance() && directional_)
        throw SettingsError("only one module may keep directional radiance (" + name +
                            " and another)");
    if (transport && transports_[int(transport->kind())] != nullptr)
        throw SettingsError(name + ": " + ToString(transport->kind()) +
                            " links already have a transport");
    if (nodes && (!transport || transport->kind() != nodes->link_kind()))
        throw SettingsError(name + ": a node module must transport its own links");
    if (transport) {
        transports_[int(transport->kind())] = transport;
        if (!nodes) claimants_.push_back(transport);
    }
    if (nodes) node_module_ = nodes;
    if (module->directional_radiance()) directional_ = module->directional_radiance();
    modules_.push_back(std::move(module));
    links_.Assign({}, {}, hierarchy_.size());
    SyncSolutionSize();
    PullModules();
}

LinkKind RadiositySystem::KindOf(NodeId receiver, NodeId source) const {
    if (node_module_ && (!hierarchy_.IsElement(receiver) || !hierarchy_.IsElement(source)))
        return node_module_->link_kind();
    for (const LinkTransport* t : claimants_)
        if (t->ClaimsElementPair(*this, receiver, source)) return t->kind();
    return LinkKind::Surface;
}

void RadiositySystem::BeginGather() {
    for (const auto& m : modules_) m->BeginGather(*this);
}

double RadiositySystem::PullModules() {
    double change = 0;
    for (auto it = modules_.rbegin(); it != modules_.rend(); ++it)
        change = std::max(change, (*it)->Pull(*this));
    return change;
}

std::size_t RadiositySystem::RefineModules(double eps, ErrorNorm norm,
                                           const ImportanceWeights* importance) {
    std::size_t added = 0;
    for (const auto& m : modules_) added += m->RefineRepresentation(*this, eps, norm, importance);
    return added;
}

void RadiositySystem::ReceivedIrradiance(std::uint32_t surface, std::span<float> down) const {
    if (node_module_)
        node_module_->ReceivedIrradiance(*this, surface, down);
    else
        std::fill(down.begin(), down.end(), 0.0f);
}

double RadiositySystem::LinkBrightness(NodeId receiver, NodeId source) const {
    Rgb rho = Reflectance(hierarchy_.Surface(receiver));
    Rgb bs = solution_.Average(source);
    if (directional_) {
        rho += directional_->DirectionalAlbedo(*this, receiver);
        if (directional_->MaxOutgoingRadiance(*this, source) > 0) {
            // Centroid to centroid, as the links' transfer records take it.
            const Vec3 toward_receiver =
                Normalize(hierarchy_.shape(receiver).ToPolygon().Centroid() -
                          hierarchy_.shape(source).ToPolygon().Centroid());
            bs += directional_->OutgoingRadiance(*this, source, toward_receiver) *
                  float(std::numbers::pi);
        }
    }
    double worst = 0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, double(rho[c]) * std::max(0.0f, bs[c]));
    return worst;
}

void RadiositySystem::ResetToEmission() {
    solution_.B.assign(hierarchy_.size() * std::size_t(solution_.stride()), 0.0f);
    solution_.E.assign(hierarchy_.size() * std::size_t(solution_.stride()), 0.0f);
    for (NodeId n = 0; n < hierarchy_.size(); ++n) {
        if (!hierarchy_.IsElement(n)) continue;
        const Rgb& e = emitted_[hierarchy_.Surface(n)];
        for (int c = 0; c < 3; ++c) solution_.Bc(n, c)[0] = e[c];
    }
    for (const auto& m : modules_) m->ResetToEmission(*this);
    PullModules();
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

std::size_t RadiositySystem::MaxRecordSize() const {
    std::size_t floats = 0;
    for (const LinkTransport* t : transports_)
        if (t) floats = std::max(floats, t->RecordSize());
    return floats;
}

std::size_t RadiositySystem::BytesPerLink() const {
    // A conservative bound when module links (clusters: 10-float records) are a share of all.
    return sizeof(Link) + sizeof(float) * MaxRecordSize();
}

}  // namespace wavelux
