#include "link/link.h"

#include <algorithm>

#include "util/check.h"

namespace wavelux {

const char* ToString(LinkKind kind) {
    switch (kind) {
        case LinkKind::Surface:
            return "surface";
        case LinkKind::Cluster:
            return "cluster";
        case LinkKind::Radiance:
            return "radiance";
    }
    return "?";
}

void LinkStore::Assign(std::vector<Link> links, std::vector<float> coupling,
                       std::size_t node_count) {
    // Counting sort by receiver: stable, O(n + nodes).
    offsets_.assign(node_count + 1, 0);
    for (const Link& l : links) {
        WAVELUX_CHECK(l.receiver < node_count && l.source < node_count);
        offsets_[l.receiver + 1]++;
    }
    for (std::size_t i = 0; i < node_count; ++i) offsets_[i + 1] += offsets_[i];
    std::vector<std::uint32_t> cursor(offsets_.begin(), offsets_.end() - 1);
    links_.assign(links.size(), Link{});
    for (const Link& l : links) links_[cursor[l.receiver]++] = l;
    coupling_ = std::move(coupling);
    receivers_.clear();
    for (std::size_t i = 0; i < node_count; ++i)
        if (offsets_[i + 1] > offsets_[i]) receivers_.push_back(NodeId(i));
}

std::size_t LinkStore::CountKind(LinkKind kind) const {
    return std::size_t(std::count_if(links_.begin(), links_.end(),
                                     [kind](const Link& l) { return l.kind == kind; }));
}

std::size_t LinkStore::MemoryBytes() const {
    return links_.capacity() * sizeof(Link) + coupling_.capacity() * sizeof(float) +
           offsets_.capacity() * sizeof(std::uint32_t) + receivers_.capacity() * sizeof(NodeId);
}

}  // namespace wavelux
