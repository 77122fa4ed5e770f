#include "solver/gather_push_pull.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>

#include "hierarchy/traversal.h"
#include "system/radiosity_system.h"
#include "util/check.h"
#include "util/stats.h"

namespace wavelux {
namespace {
StatCounter g_gathers("Solve/link transfers");

constexpr int kMaxStride = 3 * 81;

// Irradiance coefficients carried down the tree (stride floats used).
struct Coefficients {
    float v[kMaxStride];
};

// Push-pull below `root` with `down` = irradiance coefficients inherited from above it.
PushPullResult PushPullNode(RadiositySystem& system, NodeId root, const float* down,
                            bool gather_inline) {
    Hierarchy& h = system.hierarchy();
    Solution& sol = system.solution();
    const Basis& basis = system.basis();
    const int m = sol.basis_size;
    const int stride = sol.stride();
    Coefficients inherited;
    for (int k = 0; k < stride; ++k) inherited.v[k] = down ? down[k] : 0.0f;
    PushPullResult result;
    PushPullWalk(
        h, root, inherited,
        [&](NodeId node, const Coefficients& above, Coefficients& total) {
            float* e = sol.E.data() + std::size_t(node) * stride;
            if (gather_inline) {
                std::fill(e, e + stride, 0.0f);
                GatherInto(system, node, {e, std::size_t(stride)});
            }
            for (int k = 0; k < stride; ++k) total.v[k] = e[k] + above.v[k];
        },
        [&](NodeId node, int child, const Coefficients& total, Coefficients& below) {
            const int count = h.shape(node).count;
            for (int ch = 0; ch < 3; ++ch)
                basis.Push(count, child, {total.v + ch * m, std::size_t(m)},
                           {below.v + ch * m, std::size_t(m)});
        },
        [&](NodeId node, const Coefficients& total) {
            WAVELUX_DCHECK(h.IsElement(node));
            const std::uint32_t surface = h.Surface(node);
            const Rgb& rho = system.Reflectance(surface);
            const Rgb& be = system.EmittedRadiosity(surface);
            float* b = sol.B.data() + std::size_t(node) * stride;
            for (int c = 0; c < 3; ++c) {
                for (int k = 0; k < m; ++k) {
                    const float value = (k == 0 ? be[c] : 0.0f) + rho[c] * total.v[c * m + k];
                    result.change = std::max(result.change, double(std::abs(value - b[c * m + k])));
                    b[c * m + k] = value;
                }
                result.reflected = std::max(result.reflected, double(rho[c] * total.v[c * m]));
            }
        },
        [&](NodeId node) {
            const auto kids = h.Children(node);
            const std::size_t nk = kids.size();  // 4, or 2 for a flatland segment
            WAVELUX_CHECK((nk == 4 || nk == 2) && h.IsElement(node));
            float areas[4];
            for (std::size_t c = 0; c < nk; ++c) areas[c] = h.node(kids[c]).area;
            std::span<const float> child_b[4];
            for (int ch = 0; ch < 3; ++ch) {
                for (std::size_t c = 0; c < nk; ++c) child_b[c] = sol.Bc(kids[c], ch);
                basis.Pull(h.shape(node).count, {child_b, nk}, {areas, nk}, h.node(node).area,
                           sol.Bc(node, ch));
            }
        });
    return result;
}
}  // namespace

void GatherLink(const RadiositySystem& system, std::size_t index, std::span<float> gathered) {
    system.transport(system.links().links()[index].kind).Gather(system, index, 1, gathered);
}

void GatherInto(const RadiositySystem& system, NodeId node, std::span<float> gathered) {
    const LinkStore& store = system.links();
    const std::span<const Link> links = store.Into(node);
    const std::size_t base = store.Offset(node);
    for (std::size_t first = 0, end = 0; first < links.size(); first = end) {
        const LinkKind kind = links[first].kind;
        for (end = first + 1; end < links.size() && links[end].kind == kind;) ++end;
        system.transport(kind).Gather(system, base + first, end - first, gathered);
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
                GatherInto(system, node,
                           {sol.E.data() + std::size_t(node) * stride, std::size_t(stride)});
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
    if (!system.HasModules()) return;
    system.BeginGather();
    const Hierarchy& h = system.hierarchy();
    GatherReceivers(system, [&](NodeId n) { return !h.IsElement(n); });
}

PushPullResult PushPullTree(RadiositySystem& system, NodeId root, bool gather_inline) {
    const Hierarchy& h = system.hierarchy();
    if (!system.node_module() || h.node(root).parent == kNoNode || !h.IsElement(root))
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
    result.change = std::max(result.change, system.PullModules());
    return result;
}

}  // namespace wavelux
