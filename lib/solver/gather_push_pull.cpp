#include "solver/gather_push_pull.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>

#include "solver/system.h"
#include "util/check.h"
#include "util/stats.h"

namespace wavelux {
namespace {
StatCounter g_gathers("Solve/link transfers");

constexpr int kMaxStride = 3 * 81;

// Push-pull below `node` with `down` = irradiance coefficients inherited from ancestors.
PushPullResult PushPullNode(RadiositySystem& system, NodeId node, const float* down,
                            bool gather_inline) {
    Hierarchy& h = system.hierarchy();
    Solution& sol = system.solution();
    const Basis& basis = system.basis();
    const int m = sol.basis_size;
    const int stride = sol.stride();
    float* e = sol.E.data() + std::size_t(node) * stride;
    if (gather_inline) {
        std::fill(e, e + stride, 0.0f);
        for (const Link& l : system.links().Into(node))
            GatherLink(system, l, {e, std::size_t(stride)});
    }
    float total[kMaxStride];
    for (int k = 0; k < stride; ++k) total[k] = e[k] + (down ? down[k] : 0.0f);
    float* b = sol.B.data() + std::size_t(node) * stride;
    const Node& n = h.node(node);
    if (n.IsLeaf()) {
        WAVELUX_DCHECK(n.kind == NodeKind::Element);
        const std::uint32_t surface = h.Surface(node);
        const Rgb& rho = system.Reflectance(surface);
        const Rgb& be = system.EmittedRadiosity(surface);
        PushPullResult r;
        for (int c = 0; c < 3; ++c) {
            for (int k = 0; k < m; ++k) {
                const float value = (k == 0 ? be[c] : 0.0f) + rho[c] * total[c * m + k];
                r.change = std::max(r.change, double(std::abs(value - b[c * m + k])));
                b[c * m + k] = value;
            }
            r.reflected = std::max(r.reflected, double(rho[c] * total[c * m]));
        }
        return r;
    }
    const auto kids = h.Children(node);
    const std::size_t nk = kids.size();  // 4, or 2 for a flatland segment
    WAVELUX_CHECK((nk == 4 || nk == 2) && n.kind == NodeKind::Element);
    const int count = h.shape(node).count;
    PushPullResult result;
    float child_down[kMaxStride];
    for (std::size_t c = 0; c < nk; ++c) {
        for (int ch = 0; ch < 3; ++ch)
            basis.Push(count, int(c), {total + ch * m, std::size_t(m)},
                       {child_down + ch * m, std::size_t(m)});
        result.Merge(PushPullNode(system, kids[c], child_down, gather_inline));
    }
    float areas[4];
    for (std::size_t c = 0; c < nk; ++c) areas[c] = h.node(kids[c]).area;
    std::span<const float> child_b[4];
    for (int ch = 0; ch < 3; ++ch) {
        for (std::size_t c = 0; c < nk; ++c) child_b[c] = sol.Bc(kids[c], ch);
        basis.Pull(count, {child_b, nk}, {areas, nk}, n.area, sol.Bc(node, ch));
    }
    return result;
}
}  // namespace

void GatherLink(const RadiositySystem& system, const Link& link, std::span<float> gathered) {
    if (link.kind != LinkKind::Surface) {
        const TransportExtension* ext = system.ExtensionFor(link.kind);
        WAVELUX_CHECK(ext != nullptr);
        const Link* base = system.links().links().data();
        WAVELUX_DCHECK(&link >= base && &link < base + system.links().size());
        ext->Gather(system, std::size_t(&link - base), gathered);
        return;
    }
    const Solution& sol = system.solution();
    const int m = sol.basis_size;
    const std::span<const float> k = system.links().Block(link, std::size_t(m * m));
    for (int c = 0; c < 3; ++c) {
        const std::span<const float> bs = sol.Bc(link.source, c);
        for (int i = 0; i < m; ++i) {
            float acc = 0;
            for (int j = 0; j < m; ++j) acc += k[std::size_t(i * m + j)] * bs[std::size_t(j)];
            gathered[std::size_t(c * m + i)] += acc;
        }
    }
}

namespace {
// Gathers every link into the receivers `keep` selects, in parallel over receivers.
template <typename Keep>
void GatherReceivers(RadiositySystem& system, Keep keep) {
    Solution& sol = system.solution();
    const auto& receivers = system.links().receivers();
    const int stride = sol.stride();
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, receivers.size(), 256), [&](const auto& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const NodeId node = receivers[i];
                if (!keep(node)) continue;
                std::span<float> e{sol.E.data() + std::size_t(node) * stride, std::size_t(stride)};
                for (const Link& l : system.links().Into(node)) GatherLink(system, l, e);
            }
        });
}
}  // namespace

void GatherAll(RadiositySystem& system) {
    Solution& sol = system.solution();
    std::fill(sol.E.begin(), sol.E.end(), 0.0f);
    system.BeginGather();
    GatherReceivers(system, [](NodeId) { return true; });
    g_gathers += std::int64_t(system.links().size());
}

void GatherModuleReceivers(RadiositySystem& system) {
    if (!system.HasExtensions()) return;
    system.BeginGather();
    const Hierarchy& h = system.hierarchy();
    GatherReceivers(system, [&](NodeId n) { return !h.IsElement(n); });
}

PushPullResult PushPullTree(RadiositySystem& system, NodeId root, bool gather_inline) {
    const Hierarchy& h = system.hierarchy();
    if (!system.HasExtensions() || h.node(root).parent == kNoNode || !h.IsElement(root))
        return PushPullNode(system, root, nullptr, gather_inline);
    float down[kMaxStride];
    system.ReceivedIrradiance(h.Surface(root), {down, std::size_t(system.solution().stride())});
    return PushPullNode(system, root, down, gather_inline);
}

std::vector<NodeId> Roots(const RadiositySystem& system) {
    std::vector<NodeId> roots;
    const Hierarchy& h = system.hierarchy();
    for (NodeId n = 0; n < h.size(); ++n) {
        const NodeId p = h.node(n).parent;
        if (h.IsElement(n) && (p == kNoNode || !h.IsElement(p))) roots.push_back(n);
    }
    return roots;
}

PushPullResult PushPullAll(RadiositySystem& system) {
    const std::vector<NodeId> roots = Roots(system);
    PushPullResult result = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, roots.size(), 8), PushPullResult{},
        [&](const auto& r, PushPullResult best) {
            for (std::size_t i = r.begin(); i != r.end(); ++i)
                best.Merge(PushPullTree(system, roots[i], false));
            return best;
        },
        [](PushPullResult a, const PushPullResult& b) {
            a.Merge(b);
            return a;
        });
    result.change = std::max(result.change, system.PullExtensions());
    return result;
}

}  // namespace wavelux
