#pragma once
// Link: one interaction receiver ← source between two nodes. The coupling block (1 number for
// Haar, M²×M² for order M, or a module-defined transfer record) lives in LinkStore's coupling
// pool at `block`; the link keeps the visibility estimate and the oracle's last error.

#include <cstdint>
#include <span>
#include <vector>

#include "hierarchy/node.h"

namespace wavelux {

// Which transport carries a link (RadiositySystem::transport()): the core's element transport
// for Surface links, a module's for its own kinds (system/link_transport.h).
enum class LinkKind : std::uint8_t {
    Surface = 0,   // element ← element through the basis coupling block
    Cluster = 1,   // a cluster at either end (clustering/)
    Radiance = 2,  // element ← element with a glossy end: directional transfer (radiance/)
};
inline constexpr int kLinkKindCount = 3;
const char* ToString(LinkKind kind);

// Link::flags bits.
inline constexpr std::uint8_t kLinkOccluded = 1;  // no ray got through: zero coupling, kept so
                                                  // the final gather can re-test it per pixel

struct Link {
    NodeId receiver = kNoNode;
    NodeId source = kNoNode;
    std::uint32_t block = 0;  // offset of the coupling block in LinkStore::coupling
    float visibility = 1;     // estimated unoccluded fraction in [0, 1]
    float error = 0;          // oracle's estimate when the link was (re)accepted
    LinkKind kind = LinkKind::Surface;
    std::uint8_t flags = 0;
    std::uint16_t reserved = 0;
};
static_assert(sizeof(Link) == 24, "Link is meant to stay compact");

// All links of a solution, grouped by receiver (CSR over node ids) so Gather can run in
// parallel over receivers without atomics.
class LinkStore {
  public:
    // Replaces the contents; `links[i].block` indexes `coupling`. Groups by receiver.
    void Assign(std::vector<Link> links, std::vector<float> coupling, std::size_t node_count);

    std::size_t size() const { return links_.size(); }
    const std::vector<Link>& links() const { return links_; }
    const std::vector<float>& coupling() const { return coupling_; }
    std::span<const float> Block(const Link& l, std::size_t block_size) const {
        return {coupling_.data() + l.block, block_size};
    }
    // Links whose receiver is `node`.
    std::span<const Link> Into(NodeId node) const {
        if (node + 1 >= offsets_.size()) return {};
        return {links_.data() + offsets_[node], offsets_[node + 1] - offsets_[node]};
    }
    // Index of the first link into `node` (links are grouped by receiver in node order, so
    // the links into nodes a … b−1 are the range Offset(a) … Offset(b)); size() past the end.
    std::size_t Offset(NodeId node) const {
        return node < offsets_.size() ? offsets_[node] : links_.size();
    }
    // Receivers that have at least one link, ascending.
    const std::vector<NodeId>& receivers() const { return receivers_; }

    std::size_t CountKind(LinkKind kind) const;
    std::size_t MemoryBytes() const;

  private:
    std::vector<Link> links_;
    std::vector<float> coupling_;
    std::vector<std::uint32_t> offsets_;  // node_count + 1 entries
    std::vector<NodeId> receivers_;
};

}  // namespace wavelux
