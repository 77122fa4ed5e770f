#include "solver/refiner.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>

#include "kernel/quadrature.h"
#include "scene/scene.h"
#include "solver/system.h"
#include "util/interrupter.h"
#include "util/rng.h"
#include "util/stats.h"
#include "util/timer.h"
#include "visibility/element_visibility.h"

namespace wavelux {
namespace {

StatCounter g_candidates("Refine/candidates evaluated");
StatCounter g_links_created("Refine/links created");
StatCounter g_links_kept("Refine/links kept");
StatCounter g_splits("Refine/subdivisions");
StatCounter g_accepted("Oracle/accepted");
StatCounter g_refused("Oracle/refused");

enum class Action : std::uint8_t {
    Drop,
    DropFacing,
    Accept,
    Keep,
    KeepOccluded,
    SplitReceiver,
    SplitSource,
    SplitSelf
};

struct Decision {
    Action action = Action::Drop;
    bool for_visibility = false;
    bool unreliable = false;  // split because the module's sampled coupling was unphysical
    bool budget_bound = false;
    float visibility = 1;
    float error = 0;
};

constexpr std::size_t kChunk = 1 << 14;
constexpr std::size_t kMinBudgetChunk = 64;  // smallest chunk near the link budget

}  // namespace

Refiner::Refiner(RadiositySystem& system, const Visibility& visibility, const Oracle& oracle,
                 RefineSettings settings)
    : system_(system), visibility_(visibility), oracle_(oracle), settings_(settings) {}

bool Refiner::CanExchange(const RadiositySystem& system, NodeId receiver, NodeId source) {
    const Hierarchy& h = system.hierarchy();
    if (!h.IsElement(receiver) || !h.IsElement(source)) {
        const TransportExtension* ext = system.NodeExtension();
        return ext ? ext->CanExchange(system, receiver, source) : true;
    }
    const ElementShape& r = h.shape(receiver);
    const ElementShape& s = h.shape(source);
    auto any_in_front = [](const ElementShape& plane, const ElementShape& pts) {
        const Vec3 n(plane.normal), o(plane.v[0]);
        double size = 0;
        for (int i = 1; i < plane.count; ++i) size = std::max(size, Length(Vec3(plane.v[i]) - o));
        for (int i = 1; i < pts.count; ++i)
            size = std::max(size, Length(Vec3(pts.v[i]) - Vec3(pts.v[0])));
        const double tol = 1e-6 * size;
        for (int i = 0; i < pts.count; ++i)
            if (Dot(Vec3(pts.v[i]) - o, n) > tol) return true;
        return false;
    };
    return any_in_front(r, s) && any_in_front(s, r);
}

RefineStats Refiner::LinkSurfaces(Interrupter* interrupter) {
    for (const auto& ext : system_.extensions()) {
        std::vector<std::pair<NodeId, NodeId>> initial = ext->InitialPairs(system_);
        if (!initial.empty()) return RefinePairs(initial, interrupter);
    }
    std::vector<Candidate> pairs;
    const std::size_t k = system_.hierarchy().surface_count();
    for (NodeId r = 0; r < k; ++r)
        for (NodeId s = 0; s < k; ++s)
            if (r != s && CanExchange(system_, r, s)) pairs.push_back({r, s, -1});
    return Run(std::move(pairs), {}, {}, interrupter);
}

RefineStats Refiner::RefinePairs(const std::vector<std::pair<NodeId, NodeId>>& pairs,
                                 Interrupter* interrupter) {
    std::vector<Candidate> c;
    c.reserve(pairs.size());
    for (const auto& [r, s] : pairs) c.push_back({r, s, -1});
    return Run(std::move(c), {}, {}, interrupter);
}

RefineStats Refiner::Rerefine(Interrupter* interrupter) {
    std::vector<Link> old_links = system_.links().links();
    std::vector<float> old_coupling = system_.links().coupling();
    std::vector<Candidate> c;
    c.reserve(old_links.size());
    for (std::size_t i = 0; i < old_links.size(); ++i)
        c.push_back({old_links[i].receiver, old_links[i].source, std::int64_t(i)});
    return Run(std::move(c), old_links, old_coupling, interrupter);
}

RefineStats Refiner::Run(std::vector<Candidate> candidates, const std::vector<Link>& old_links,
                         const std::vector<float>& old_coupling, Interrupter* interrupter) {
    Timer timer;
    RefineStats stats;
    Hierarchy& h = system_.hierarchy();
    const Basis& basis = system_.basis();
    const std::size_t block_size = std::size_t(basis.size() * basis.size());
    // Links with a module node at either end belong to the node module; element links an
    // extension claims get its kind and record (after the basis block it starts with).
    const TransportExtension* node_ext = system_.NodeExtension();
    std::size_t slot = block_size;
    for (const auto& e : system_.extensions()) slot = std::max(slot, e->RecordSize());
    auto is_module = [&](NodeId r, NodeId s) { return !h.IsElement(r) || !h.IsElement(s); };
    auto owner = [&](NodeId r, NodeId s) -> const TransportExtension* {
        return is_module(r, s) ? node_ext : system_.Claimant(r, s);
    };
    auto kind_of = [&](NodeId r, NodeId s) {
        const TransportExtension* e = owner(r, s);
        return e ? e->link_kind() : LinkKind::Surface;
    };
    auto size_of = [&](LinkKind kind) {
        return kind == LinkKind::Surface ? block_size : system_.ExtensionFor(kind)->RecordSize();
    };
    const double eps = settings_.eps;
    const double partial_eps = eps * settings_.partial_visibility_scale;

    std::vector<Link> links;
    std::vector<float> coupling;
    ProgressTask progress(interrupter, "Refine", candidates.size());

    // Which end to split: the oracle's preference if that end may still be subdivided,
    // otherwise the other end; false when neither may (RecursionLimit).
    auto choose_split = [&](SplitEnd preferred, NodeId r, NodeId s, double limit, SplitEnd* end) {
        // An element may split while each child keeps at least `limit`: area ≥ 4·limit for
        // quads and triangles, length ≥ 2·limit for flatland segments (whose "area" is their
        // length; the limit is then a length, RefineSettings::min_area).
        auto can = [&](NodeId n) {
            if (!h.IsElement(n)) return !h.node(n).IsLeaf();  // a module node opens
            const double children = h.shape(n).count == 2 ? 2.0 : 4.0;
            return double(h.node(n).area) >= children * limit;
        };
        const bool cr = can(r), cs = can(s);
        if (!cr && !cs) return false;
        if (preferred == SplitEnd::Receiver)
            *end = cr ? SplitEnd::Receiver : SplitEnd::Source;
        else
            *end = cs ? SplitEnd::Source : SplitEnd::Receiver;
        return true;
    };

    std::atomic<std::uint64_t> ray_count{0};
    auto module_visibility = [&](const Candidate& c, int rays, std::uint64_t seed) {
        std::uint64_t cast = 0;
        const float v =
            node_ext->EstimateVisibility(system_, visibility_, c.receiver, c.source, rays,
                                         HashSeed(seed, c.receiver, c.source), &cast);
        ray_count += cast;
        return v;
    };
    std::vector<Decision> decisions;
    std::vector<float> blocks;
    std::vector<Candidate> next;
    while (!candidates.empty()) {
        ++stats.rounds;
        next.clear();
        for (std::size_t start = 0, n = 0; start < candidates.size(); start += n) {
            // Every pending pair (the rest of this round and the children already split for
            // the next) ends as at least one link unless dropped, so the budget counts them.
            // Near the budget the chunks shrink, as each split adds up to three pairs (an
            // element's four children) or more (a cluster's): the count ends within
            // 3 × kMinBudgetChunk of max_links for element splits.
            const std::size_t pending = links.size() + (candidates.size() - start) + next.size();
            const bool budget = settings_.max_links > 0 && pending >= settings_.max_links;
            n = std::min(kChunk, candidates.size() - start);
            if (settings_.max_links > 0 && !budget)
                n = std::min(n, std::max(kMinBudgetChunk, (settings_.max_links - pending) / 3));
            if (budget) stats.budget_reached = true;
            decisions.assign(n, Decision{});
            blocks.assign(n * slot, 0.0f);
            system_.SyncSolutionSize();  // the oracle reads B of nodes created last chunk

            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const auto& range) {
                for (std::size_t i = range.begin(); i != range.end(); ++i) {
                    const Candidate& c = candidates[start + i];
                    Decision& d = decisions[i];
                    if (c.receiver == c.source) {
                        d.action = Action::SplitSelf;
                        continue;
                    }
                    if (c.existing < 0 && !CanExchange(system_, c.receiver, c.source)) {
                        d.action = Action::DropFacing;
                        continue;
                    }
                    // A kept occluded module link is re-tested with more rays before anything
                    // else: still occluded, it stays as it is (its pairs are not refined for
                    // light that cannot pass); seen now, it is judged as a new link.
                    std::int64_t existing = c.existing;
                    float retested = -1;
                    if (existing >= 0 && (old_links[std::size_t(existing)].flags & kLinkOccluded) &&
                        is_module(c.receiver, c.source)) {
                        retested =
                            module_visibility(c, 4 * settings_.visibility_rays, settings_.seed + 1);
                        if (retested <= 0) {
                            d.action = Action::KeepOccluded;
                            d.error = old_links[std::size_t(existing)].error;
                            continue;
                        }
                        existing = -1;
                    }
                    const OracleEstimate est = oracle_.Estimate(system_, c.receiver, c.source);
                    d.error = float(est.error);
                    SplitEnd end = est.preferred;
                    if (est.error > eps && choose_split(est.preferred, c.receiver, c.source,
                                                        settings_.min_area, &end)) {
                        if (budget) {
                            d.budget_bound = true;
                        } else {
                            d.action = end == SplitEnd::Receiver ? Action::SplitReceiver
                                                                 : Action::SplitSource;
                            continue;
                        }
                    }
                    const bool module = is_module(c.receiver, c.source);
                    const Polygon rp = h.shape(c.receiver).ToPolygon();
                    const Polygon sp = h.shape(c.source).ToPolygon();
                    // Visible fraction of the source from the cell of each coupling point.
                    thread_local std::vector<QuadraturePoint> points;
                    thread_local std::vector<float> fractions;
                    if (existing >= 0) {
                        d.visibility = old_links[std::size_t(existing)].visibility;
                    } else if (retested > 0) {
                        d.visibility = retested;
                    } else if (module) {
                        d.visibility =
                            module_visibility(c, settings_.visibility_rays, settings_.seed);
                    } else {
                        const int order = basis.CouplingOrder(rp, sp);
                        points.clear();
                        AppendPolygonRule(rp, order, points);
                        fractions.resize(points.size());
                        const std::uint64_t seed = HashSeed(settings_.seed, c.receiver, c.source);
                        ray_count += std::uint64_t(
                            EstimateCellVisibility(visibility_, rp, order, sp,
                                                   settings_.visibility_rays, seed, fractions));
                        double wsum = 0, vsum = 0;
                        for (std::size_t q = 0; q < points.size(); ++q) {
                            wsum += points[q].w;
                            vsum += points[q].w * fractions[q];
                        }
                        d.visibility = float(wsum > 0 ? vsum / wsum : 0.0);
                    }
                    if (d.visibility <= 0) {
                        // Kept with zero transfer: occluded emitter links for the final gather
                        // to re-test per pixel, and module links so re-refinement can open
                        // them once their source is bright (a first pass sees dark sources).
                        const bool emitter =
                            !module && system_.EmittedRadiosity(h.Surface(c.source)).Max() > 0;
                        d.action = (settings_.keep_occluded_emitter_links && emitter) || module
                                       ? Action::KeepOccluded
                                       : Action::Drop;
                        continue;
                    }
                    if (d.visibility < 1 && !budget &&
                        oracle_.PartiallyVisibleError(system_, c.receiver, c.source, est,
                                                      d.visibility) > partial_eps &&
                        choose_split(est.preferred, c.receiver, c.source,
                                     settings_.min_visibility_area, &end)) {
                        d.action =
                            end == SplitEnd::Receiver ? Action::SplitReceiver : Action::SplitSource;
                        d.for_visibility = true;
                        continue;
                    }
                    if (existing >= 0) {
                        d.action = Action::Keep;
                    } else if (module) {
                        const std::span<float> record{blocks.data() + i * slot,
                                                      node_ext->RecordSize()};
                        node_ext->Coupling(system_, c.receiver, c.source, d.visibility, record);
                        d.action = Action::Accept;
                        if (!budget &&
                            node_ext->CouplingUnreliable(system_, c.receiver, c.source, record) &&
                            choose_split(est.preferred, c.receiver, c.source, settings_.min_area,
                                         &end)) {
                            d.action = end == SplitEnd::Receiver ? Action::SplitReceiver
                                                                 : Action::SplitSource;
                            d.unreliable = true;
                        }
                    } else {
                        d.action = Action::Accept;
                        basis.Coupling(rp, Vec3(h.shape(c.receiver).normal), sp,
                                       Vec3(h.shape(c.source).normal), points, fractions,
                                       {blocks.data() + i * slot, block_size});
                        if (const TransportExtension* claim =
                                system_.Claimant(c.receiver, c.source))
                            claim->Coupling(system_, c.receiver, c.source, d.visibility,
                                            {blocks.data() + i * slot, claim->RecordSize()});
                    }
                }
                progress.Advance(range.size());
            });

            // Apply the decisions in candidate order (deterministic).
            for (std::size_t i = 0; i < n; ++i) {
                const Candidate& c = candidates[start + i];
                const Decision& d = decisions[i];
                if (d.budget_bound) stats.budget_reached = true;
                switch (d.action) {
                    case Action::DropFacing:
                        ++stats.dropped_facing;
                        break;
                    case Action::Drop:
                        ++stats.dropped_invisible;
                        break;
                    case Action::KeepOccluded: {
                        Link l;
                        l.receiver = c.receiver;
                        l.source = c.source;
                        l.visibility = 0;
                        l.error = d.error;
                        l.flags = kLinkOccluded;
                        l.kind = kind_of(c.receiver, c.source);
                        l.block = std::uint32_t(coupling.size());
                        coupling.insert(coupling.end(), size_of(l.kind), 0.0f);
                        links.push_back(l);
                        ++stats.kept_occluded;
                        break;
                    }
                    case Action::Keep:
                    case Action::Accept: {
                        Link l;
                        l.receiver = c.receiver;
                        l.source = c.source;
                        l.visibility = d.visibility;
                        l.error = d.error;
                        l.kind = kind_of(c.receiver, c.source);
                        l.block = std::uint32_t(coupling.size());
                        const float* src =
                            d.action == Action::Keep
                                ? old_coupling.data() + old_links[std::size_t(c.existing)].block
                                : blocks.data() + i * slot;
                        if (d.action == Action::Keep)
                            l.kind = old_links[std::size_t(c.existing)].kind;
                        coupling.insert(coupling.end(), src, src + size_of(l.kind));
                        links.push_back(l);
                        (d.action == Action::Keep ? stats.kept : stats.new_links)++;
                        break;
                    }
                    case Action::SplitReceiver:
                    case Action::SplitSource: {
                        const bool rec = d.action == Action::SplitReceiver;
                        const NodeId split = rec ? c.receiver : c.source;
                        if (h.IsElement(split)) h.Subdivide(split);
                        for (NodeId child : h.Children(split))
                            next.push_back(rec ? Candidate{child, c.source, -1}
                                               : Candidate{c.receiver, child, -1});
                        (rec ? stats.split_receiver : stats.split_source)++;
                        if (d.for_visibility) ++stats.split_visibility;
                        if (d.unreliable) ++stats.split_unreliable;
                        break;
                    }
                    case Action::SplitSelf: {
                        // Every ordered pair of distinct children, plus each child's own
                        // self-link when it has children of its own (a planar element does
                        // not see itself).
                        const auto kids = h.Children(c.receiver);
                        for (NodeId a : kids) {
                            for (NodeId b : kids)
                                if (a != b) next.push_back({a, b, -1});
                            if (!h.IsElement(a)) next.push_back({a, a, -1});
                        }
                        ++stats.split_self;
                        break;
                    }
                }
            }
            stats.candidates += n;
        }
        candidates.swap(next);
        progress.SetTotal(stats.candidates + candidates.size());
    }
    system_.SyncSolutionSize();
    stats.links = links.size();
    g_candidates += std::int64_t(stats.candidates);
    g_links_created += std::int64_t(stats.new_links);
    g_links_kept += std::int64_t(stats.kept);
    g_splits += std::int64_t(stats.split_receiver + stats.split_source);
    g_accepted += std::int64_t(stats.new_links + stats.kept);
    g_refused += std::int64_t(stats.split_receiver + stats.split_source);
    stats.rays = ray_count.load();
    system_.links().Assign(std::move(links), std::move(coupling), h.size());
    stats.seconds = timer.Seconds();
    return stats;
}

}  // namespace wavelux
