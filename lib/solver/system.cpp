#include "solver/system.h"

#include <algorithm>
#include <numbers>

#include "scene/scene.h"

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
    extension_ = std::move(extension);
    links_.Assign({}, {}, hierarchy_.size());
    SyncSolutionSize();
    if (extension_) extension_->Pull(*this);
}

void RadiositySystem::ResetToEmission() {
    solution_.B.assign(hierarchy_.size() * std::size_t(solution_.stride()), 0.0f);
    solution_.E.assign(hierarchy_.size() * std::size_t(solution_.stride()), 0.0f);
    for (NodeId n = 0; n < hierarchy_.size(); ++n) {
        if (!hierarchy_.IsElement(n)) continue;
        const Rgb& e = emitted_[hierarchy_.Surface(n)];
        for (int c = 0; c < 3; ++c) solution_.Bc(n, c)[0] = e[c];
    }
    if (extension_) {
        extension_->ResetToEmission(*this);
        extension_->Pull(*this);
    }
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
    return sizeof(Link) + sizeof(float) * std::size_t(basis_->size() * basis_->size());
}

}  // namespace wavelux
