#include "solver/refiner.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>

#include "system/node_module.h"
#include "system/radiosity_system.h"
#include "util/interrupter.h"
#include "util/rng.h"
#include "util/stats.h"
#include "util/timer.h"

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

constexpr std::size_t kChunk = 1 << 14;
constexpr std::size_t kMinBudgetChunk = 64;  // smallest chunk near the link budget

Action SplitAction(SplitEnd end) {
    return end == SplitEnd::Receiver ? Action::SplitReceiver : Action::SplitSource;
}

}  // namespace

struct Refiner::Decision {
    Action action = Action::Drop;
    LinkKind kind = LinkKind::Surface;
    bool for_visibility = false;
    bool unreliable = false;  // split because the transport's sampled coupling was unphysical
    bool budget_bound = false;
    float visibility = 1;
    float error = 0;
};

// What one Run() shares between its decisions and their application.
struct Refiner::Pass {
    const std::vector<Link>& old_links;
    const std::vector<float>& old_coupling;
    std::vector<Link> links;
    std::vector<float> coupling;
    std::vector<Candidate> next;
    RefineStats stats;
    mutable std::atomic<std::uint64_t> rays{0};  // counted by concurrent decisions
};

Refiner::Refiner(RadiositySystem& system, const Visibility& visibility, const Oracle& oracle,
                 RefineSettings settings)
    : system_(system), visibility_(visibility), oracle_(oracle), settings_(settings) {}

RefineStats Refiner::LinkSurfaces(Interrupter* interrupter) {
    if (const NodeModule* nodes = system_.node_module())
        return RefinePairs(nodes->InitialPairs(system_), interrupter);
    std::vector<Candidate> pairs;
    const std::size_t k = system_.hierarchy().surface_count();
    for (NodeId r = 0; r < k; ++r)
        for (NodeId s = 0; s < k; ++s)
            if (r != s && system_.transport(system_.KindOf(r, s)).CanExchange(system_, r, s))
                pairs.push_back({r, s, -1});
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

Refiner::Decision Refiner::Decide(const Pass& pass, const Candidate& c, bool budget,
                                  std::span<float> record) const {
    const Hierarchy& h = system_.hierarchy();
    Decision d;
    if (c.receiver == c.source) {
        d.action = Action::SplitSelf;
        return d;
    }
    d.kind = system_.KindOf(c.receiver, c.source);
    const LinkTransport& transport = system_.transport(d.kind);
    if (c.existing < 0 && !transport.CanExchange(system_, c.receiver, c.source)) {
        d.action = Action::DropFacing;
        return d;
    }
    // Which end to split: the oracle's preference if that end may still be subdivided,
    // otherwise the other end; false when neither may (RecursionLimit). An element may split
    // while each child keeps at least `limit`: area ≥ 4·limit for quads and triangles,
    // length ≥ 2·limit for flatland segments (whose "area" is their length); a module node
    // opens into its children.
    auto choose_split = [&](SplitEnd preferred, double limit, SplitEnd* end) {
        auto can = [&](NodeId n) {
            if (!h.IsElement(n)) return !h.node(n).IsLeaf();
            const double children = h.shape(n).count == 2 ? 2.0 : 4.0;
            return double(h.node(n).area) >= children * limit;
        };
        const bool cr = can(c.receiver), cs = can(c.source);
        if (!cr && !cs) return false;
        if (preferred == SplitEnd::Receiver)
            *end = cr ? SplitEnd::Receiver : SplitEnd::Source;
        else
            *end = cs ? SplitEnd::Source : SplitEnd::Receiver;
        return true;
    };
    thread_local LinkSampling sampling;
    auto measure = [&](int rays, std::uint64_t seed) {
        const float v =
            transport.EstimateVisibility(system_, visibility_, c.receiver, c.source, rays,
                                         HashSeed(seed, c.receiver, c.source), sampling);
        pass.rays += sampling.rays;
        return v;
    };
    // A kept occluded link whose transport re-tests them is measured again with more rays
    // before anything else: still occluded, it stays as it is (its pairs are not refined for
    // light that cannot pass); seen now, it is judged as a new link.
    std::int64_t existing = c.existing;
    float retested = -1;
    if (existing >= 0 && (pass.old_links[std::size_t(existing)].flags & kLinkOccluded) &&
        transport.RetestsOccluded()) {
        retested = measure(4 * settings_.visibility_rays, settings_.seed + 1);
        if (retested <= 0) {
            d.action = Action::KeepOccluded;
            d.error = pass.old_links[std::size_t(existing)].error;
            return d;
        }
        existing = -1;
    }
    const OracleEstimate est = oracle_.Estimate(system_, c.receiver, c.source);
    d.error = float(est.error);
    SplitEnd end = est.preferred;
    if (est.error > settings_.eps && choose_split(est.preferred, settings_.min_area, &end)) {
        if (!budget) {
            d.action = SplitAction(end);
            return d;
        }
        d.budget_bound = true;
    }
    if (existing >= 0)
        d.visibility = pass.old_links[std::size_t(existing)].visibility;
    else if (retested > 0)
        d.visibility = retested;
    else
        d.visibility = measure(settings_.visibility_rays, settings_.seed);
    if (d.visibility <= 0) {
        d.action = transport.KeepsOccluded(system_, c.receiver, c.source) ? Action::KeepOccluded
                                                                          : Action::Drop;
        return d;
    }
    if (d.visibility < 1 && !budget &&
        oracle_.PartiallyVisibleError(system_, c.receiver, c.source, est, d.visibility) >
            settings_.eps * settings_.partial_visibility_scale &&
        choose_split(est.preferred, settings_.min_visibility_area, &end)) {
        d.action = SplitAction(end);
        d.for_visibility = true;
        return d;
    }
    if (existing >= 0) {
        d.action = Action::Keep;
        return d;
    }
    const std::span<float> own = record.first(transport.RecordSize());
    transport.Couple(system_, c.receiver, c.source, d.visibility, sampling, own);
    d.action = Action::Accept;
    if (!budget && transport.Unreliable(system_, c.receiver, c.source, own) &&
        choose_split(est.preferred, settings_.min_area, &end)) {
        d.action = SplitAction(end);
        d.unreliable = true;
    }
    return d;
}

void Refiner::Apply(Pass& pass, const Candidate& c, const Decision& d,
                    std::span<const float> record) const {
    Hierarchy& h = system_.hierarchy();
    RefineStats& stats = pass.stats;
    if (d.budget_bound) stats.budget_reached = true;
    auto add_link = [&](float visibility, std::uint8_t flags, LinkKind kind,
                        std::span<const float> values) {
        Link l;
        l.receiver = c.receiver;
        l.source = c.source;
        l.visibility = visibility;
        l.error = d.error;
        l.flags = flags;
        l.kind = kind;
        l.block = std::uint32_t(pass.coupling.size());
        const std::size_t size = system_.transport(kind).RecordSize();
        if (values.empty())
            pass.coupling.insert(pass.coupling.end(), size, 0.0f);
        else
            pass.coupling.insert(pass.coupling.end(), values.begin(), values.begin() + size);
        pass.links.push_back(l);
    };
    switch (d.action) {
        case Action::DropFacing:
            ++stats.dropped_facing;
            break;
        case Action::Drop:
            ++stats.dropped_invisible;
            break;
        case Action::KeepOccluded:
            add_link(0, kLinkOccluded, d.kind, {});
            ++stats.kept_occluded;
            break;
        case Action::Accept:
            add_link(d.visibility, 0, d.kind, record);
            ++stats.new_links;
            break;
        case Action::Keep: {
            const Link& old = pass.old_links[std::size_t(c.existing)];
            const std::size_t size = system_.transport(old.kind).RecordSize();
            add_link(d.visibility, 0, old.kind, {pass.old_coupling.data() + old.block, size});
            ++stats.kept;
            break;
        }
        case Action::SplitReceiver:
        case Action::SplitSource: {
            const bool rec = d.action == Action::SplitReceiver;
            const NodeId split = rec ? c.receiver : c.source;
            if (h.IsElement(split)) h.Subdivide(split);
            for (NodeId child : h.Children(split))
                pass.next.push_back(rec ? Candidate{child, c.source, -1}
                                        : Candidate{c.receiver, child, -1});
            (rec ? stats.split_receiver : stats.split_source)++;
            if (d.for_visibility) ++stats.split_visibility;
            if (d.unreliable) ++stats.split_unreliable;
            break;
        }
        case Action::SplitSelf: {
            // Every ordered pair of distinct children, plus each child's own self-link when it
            // has children of its own (a planar element does not see itself).
            const auto kids = h.Children(c.receiver);
            for (NodeId a : kids) {
                for (NodeId b : kids)
                    if (a != b) pass.next.push_back({a, b, -1});
                if (!h.IsElement(a)) pass.next.push_back({a, a, -1});
            }
            ++stats.split_self;
            break;
        }
    }
}

RefineStats Refiner::Run(std::vector<Candidate> candidates, const std::vector<Link>& old_links,
                         const std::vector<float>& old_coupling, Interrupter* interrupter) {
    Timer timer;
    Hierarchy& h = system_.hierarchy();
    // Every record of a chunk gets the largest record size of any transport.
    const std::size_t slot = system_.MaxRecordSize();
    Pass pass{old_links, old_coupling, {}, {}, {}, {}, {}};
    RefineStats& stats = pass.stats;
    ProgressTask progress(interrupter, "Refine", candidates.size());
    std::vector<Decision> decisions;
    std::vector<float> records;
    while (!candidates.empty()) {
        ++stats.rounds;
        pass.next.clear();
        for (std::size_t start = 0, n = 0; start < candidates.size(); start += n) {
            // Every pending pair (the rest of this round and the children already split for
            // the next) ends as at least one link unless dropped, so the budget counts them.
            // Near the budget the chunks shrink, as each split adds up to three pairs (an
            // element's four children) or more (a cluster's): the count ends within
            // 3 × kMinBudgetChunk of max_links for element splits.
            const std::size_t pending =
                pass.links.size() + (candidates.size() - start) + pass.next.size();
            const bool budget = settings_.max_links > 0 && pending >= settings_.max_links;
            n = std::min(kChunk, candidates.size() - start);
            if (settings_.max_links > 0 && !budget)
                n = std::min(n, std::max(kMinBudgetChunk, (settings_.max_links - pending) / 3));
            if (budget) stats.budget_reached = true;
            decisions.assign(n, Decision{});
            records.assign(n * slot, 0.0f);
            system_.SyncSolutionSize();  // the oracle reads B of nodes created last chunk
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const auto& range) {
                for (std::size_t i = range.begin(); i != range.end(); ++i)
                    decisions[i] = Decide(pass, candidates[start + i], budget,
                                          {records.data() + i * slot, slot});
                progress.Advance(range.size());
            });
            for (std::size_t i = 0; i < n; ++i)
                Apply(pass, candidates[start + i], decisions[i], {records.data() + i * slot, slot});
            stats.candidates += n;
        }
        candidates.swap(pass.next);
        progress.SetTotal(stats.candidates + candidates.size());
    }
    system_.SyncSolutionSize();
    stats.links = pass.links.size();
    g_candidates += std::int64_t(stats.candidates);
    g_links_created += std::int64_t(stats.new_links);
    g_links_kept += std::int64_t(stats.kept);
    g_splits += std::int64_t(stats.split_receiver + stats.split_source);
    g_accepted += std::int64_t(stats.new_links + stats.kept);
    g_refused += std::int64_t(stats.split_receiver + stats.split_source);
    stats.rays = pass.rays.load();
    system_.links().Assign(std::move(pass.links), std::move(pass.coupling), h.size());
    stats.seconds = timer.Seconds();
    return stats;
}

}  // namespace wavelux
