#pragma once
// Refiner: the seed's ProjectKernel (§4.3.1) over the shared interfaces.
//
//   ProjectKernel(r, s):
//     error = Oracle(r, s)
//     if Acceptable(error) or RecursionLimit(r, s): link r ← s (coupling by its transport)
//     else: subdivide PreferredSubdivision(r, s) and recurse on its children
//
// The recursion runs breadth first in rounds of chunks: every pending pair of a chunk is
// decided in parallel (culling, oracle, visibility, coupling record: all asked of the pair's
// link transport, system/link_transport.h), then one thread applies the decisions in
// candidate order (creates children lazily, records links, queues child pairs), so the result
// does not depend on the number of threads. Partially visible links refine further, down to
// the visibility limit. Re-refinement (multigridding) feeds the existing links back in: a link
// whose error is still acceptable is kept as it is, one whose error grew is replaced by finer
// links.

#include <cstdint>
#include <vector>

#include "link/link.h"
#include "oracle/oracle.h"

namespace wavelux {

class RadiositySystem;
class Visibility;
class Interrupter;

struct RefineSettings {
    double eps = 1e-3;  // Acceptable: oracle error ≤ eps
    // RecursionLimit: elements smaller than 4·min_area stay whole (flatland segments: shorter
    // than 2·min_area, which is then a length).
    double min_area = 0;
    double min_visibility_area = 0;  // partial-visibility refinement stops at this area
    // A partially visible link is refined while its error exceeds eps × this factor.
    double partial_visibility_scale = 0.25;
    int visibility_rays = 16;
    std::uint64_t seed = 0;
    std::size_t max_links = 0;  // 0: unlimited; otherwise stop subdividing at this many links
};

struct RefineStats {
    std::uint64_t candidates = 0, links = 0, kept = 0, new_links = 0, split_receiver = 0,
                  split_source = 0, split_self = 0, split_visibility = 0, split_unreliable = 0,
                  dropped_invisible = 0, kept_occluded = 0, dropped_facing = 0, rays = 0;
    int rounds = 0;
    std::size_t max_links = 0;  // the pass's link budget (0: none)
    bool budget_reached = false;
    double seconds = 0;
};

class Refiner {
  public:
    Refiner(RadiositySystem& system, const Visibility& visibility, const Oracle& oracle,
            RefineSettings settings);

    // Initial linking: ProjectKernel over every ordered pair of input surfaces that can
    // exchange light (back-to-back and coplanar pairs are skipped), or over the node module's
    // starting pairs (the root cluster's self-link) when one is attached. Replaces all links.
    RefineStats LinkSurfaces(Interrupter* interrupter);
    // Re-examines every existing link with the current solution and settings.
    RefineStats Rerefine(Interrupter* interrupter);
    // ProjectKernel from explicit starting pairs (used by modules and tests). Replaces links.
    RefineStats RefinePairs(const std::vector<std::pair<NodeId, NodeId>>& pairs,
                            Interrupter* interrupter);

    const RefineSettings& settings() const { return settings_; }

  private:
    struct Candidate {
        NodeId receiver, source;
        std::int64_t existing;  // index into the previous links, or -1
    };
    struct Decision;
    struct Pass;
    RefineStats Run(std::vector<Candidate> candidates, const std::vector<Link>& old_links,
                    const std::vector<float>& old_coupling, Interrupter* interrupter);
    // The decision for one candidate (thread-safe); fills its record in `record`.
    Decision Decide(const Pass& pass, const Candidate& c, bool budget,
                    std::span<float> record) const;
    // Applies one decision (one thread, candidate order).
    void Apply(Pass& pass, const Candidate& c, const Decision& d,
               std::span<const float> record) const;

    RadiositySystem& system_;
    const Visibility& visibility_;
    const Oracle& oracle_;
    RefineSettings settings_;
};

}  // namespace wavelux
