#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>

#include "clustering/cluster_sampling.h"
#include "clustering/cluster_transport.h"
#include "system/directional_radiance.h"
#include "system/importance_field.h"
#include "system/radiosity_system.h"
#include "util/check.h"

namespace wavelux {

// The adjoint of the cluster transfer, exactly transposed. Forward, surface j of a source
// cluster C adds A_j B_j (n_j·d)₊ / π to C's intensity toward the link's direction d (oriented
// transfer; A_j B_j / (4π) isotropic), so of the importance a link takes back from its
// receiver, j's radiosity gets the share A_j (n_j·d)₊ / P_C(d) (A_j / A_C): an importance
// density (per unit area) of importance × (n_j·d)₊ / P_C(d). Each link's d and 1/P_C(d) are
// kept, grouped by source cluster, and a surface sums the shares of the links out of all its
// ancestor clusters: per sweep the same work as the forward gather's intensities. A cluster
// receiver gives surface i the irradiance flux · Σ_a (n_i·a)₊² H_a (the link's ambient cube;
// flux / 4 isotropic), so its importance per unit of the link's irradiance is
// Σ_a H_a Σ_i A_i (n_i·a)₊² r_i / Σ_a H_a Σ_i A_i (n_i·a)₊², r_i surface i's reflected
// importance: six sums per cluster, added up the cluster tree each sweep. This transposes the
// diffuse transfer; the glossy intensity a source cluster adds (I_dir, Ω-links) takes the
// same share, which the importance solve hands to the glossy surfaces' directions spread by
// ∫cosθ dω (importance.h), as it does with the directional reflection of a cluster's light.
class ClusterTransport::Adjoint final : public ModuleAdjoint,
                                        public LinkAdjoint,
                                        public NodeAdjoint {
  public:
    Adjoint(const RadiositySystem& system, const ClusterTransport& ct)
        : system_(system), ct_(ct), oriented_(ct.settings_.transfer == ClusterTransfer::Oriented) {
        const std::size_t clusters = ct.info_.size();
        even_.assign(clusters, 0.0);
        reflected_.assign(clusters, {});
        // Each cluster link's unit coupling, once per solve.
        const std::vector<Link>& all = system.links().links();
        coupling_.assign(all.size(), 0.0f);
        tbb::parallel_for(std::size_t(0), all.size(), [&](std::size_t i) {
            if (all[i].kind == LinkKind::Cluster) coupling_[i] = float(ct.UnitCoupling(system, i));
        });
        if (!oriented_) return;
        // Links out of each cluster, grouped by source (a counting sort; within a source in
        // link order, so by_link_ below is sorted by link index).
        const std::vector<Link>& links = system.links().links();
        out_first_.assign(clusters + 1, 0);
        for (const Link& l : links)
            if (IsClusterSource(l)) ++out_first_[Cluster(l.source) + 1];
        for (std::size_t c = 0; c < clusters; ++c) out_first_[c + 1] += out_first_[c];
        out_.resize(out_first_[clusters]);
        by_link_.reserve(out_.size());
        std::vector<std::uint32_t> fill(out_first_.begin(), out_first_.end() - 1);
        for (std::size_t i = 0; i < links.size(); ++i) {
            if (!IsClusterSource(links[i])) continue;
            const std::uint32_t e = fill[Cluster(links[i].source)]++;
            out_[e].link = std::uint32_t(i);
            by_link_.push_back(e);
        }
        tbb::parallel_for(std::size_t(0), out_.size(), [&](std::size_t e) {
            const Link& l = links[out_[e].link];
            const std::span<const float> rec = system.links().Block(l, kClusterRecordSize);
            const Vec3f d(rec[0], rec[1], rec[2]);
            const ClusterNodeInfo& info = ct.info(l.source);
            const float projected =
                ProjectedSum(&ct.normal_[info.first], &ct.area_[info.first], info.count, d);
            out_[e].direction = d;
            out_[e].inv_projected = projected > 0 ? 1 / projected : 0.0f;
        });
    }

    void BeginSweep(std::span<const double> reflected) override {
        // Each cluster's sums over its surfaces, added up the cluster tree (children come
        // before their parents): Σ A (n·a)₊² r per axis a (oriented), Σ A r (isotropic).
        const Hierarchy& h = system_.hierarchy();
        for (std::size_t c = 0; c < ct_.info_.size(); ++c) {
            std::array<double, 6> sum{};
            for (NodeId child : h.Children(ct_.info_[c].node)) {
                if (!h.IsElement(child)) {
                    const std::array<double, 6>& below = reflected_[Cluster(child)];
                    for (int a = 0; a < 6; ++a) sum[std::size_t(a)] += below[std::size_t(a)];
                    continue;
                }
                const std::uint32_t j = ct_.position_[h.Surface(child)];
                const double r = reflected[h.Surface(child)] * ct_.area_[j];
                if (!oriented_) {
                    sum[0] += r;
                    continue;
                }
                for (int axis = 0; axis < 3; ++axis) {
                    const double v = ct_.normal_[j][axis];
                    sum[std::size_t(v > 0 ? 2 * axis : 2 * axis + 1)] += r * v * v;
                }
            }
            reflected_[c] = sum;
        }
    }

    LinkAdjoint* link_adjoint() override { return this; }
    NodeAdjoint* node_adjoint() override { return this; }

    void Transpose(std::size_t first, std::size_t count, ImportanceField& field) override {
        const LinkStore& store = system_.links();
        const Hierarchy& h = system_.hierarchy();
        for (std::size_t i = first; i < first + count; ++i) {
            const Link& l = store.links()[i];
            const float coupling = coupling_[i];
            if (!(coupling > 0) || l.receiver == l.source) continue;
            const std::span<const float> rec = store.Block(l, kClusterRecordSize);
            const Vec3 d(rec[0], rec[1], rec[2]);  // from the source toward the receiver
            // What the receiver passes back per unit of the link's irradiance: a cluster's
            // surfaces by the link's spread; an element's B and, when directional, its
            // reflection of light arriving from −d.
            double v = 0;
            if (!h.IsElement(l.receiver)) {
                v = ReceiverImportance(i);
            } else {
                v = field.Reflected(l.receiver);
                if (field.directional) v += field.directional->ReceiverImportance(l.receiver, -d);
            }
            const double importance = coupling * h.node(l.receiver).area * v;
            if (!h.IsElement(l.source)) {
                GatherAtSource(i, importance);
                continue;
            }
            field.Deposit(l.source, importance);
            // A directional element source sends what the link reads toward d.
            if (field.directional) field.directional->GatherToward(l.source, d, importance);
        }
    }

    void PushDown(std::span<double> down) override {
        const Hierarchy& h = system_.hierarchy();
        for (OutLink& o : out_) o.importance *= o.inv_projected;  // per unit projected area
        tbb::parallel_for(std::size_t(0), down.size(), [&](std::size_t s) {
            const Vec3f& n = ct_.normal_[ct_.position_[s]];
            double v = 0;
            for (NodeId p = h.node(NodeId(s)).parent; p != kNoNode; p = h.node(p).parent) {
                const std::size_t c = Cluster(p);
                v += even_[c];
                if (!oriented_) continue;
                for (std::uint32_t e = out_first_[c]; e < out_first_[c + 1]; ++e) {
                    const OutLink& o = out_[e];
                    if (o.importance != 0) v += o.importance * std::max(0.0f, Dot(n, o.direction));
                }
            }
            down[s] = v;
        });
        std::fill(even_.begin(), even_.end(), 0.0);
        for (OutLink& o : out_) o.importance = 0;
    }

  private:
    // The importance per unit irradiance a link into a cluster brings back from its surfaces.
    double ReceiverImportance(std::size_t link_index) const {
        const Link& l = system_.links().links()[link_index];
        const std::size_t c = Cluster(l.receiver);
        if (!oriented_) {
            const double area = ct_.info_[c].area;
            return area > 0 ? reflected_[c][0] / area : 0.0;
        }
        const std::span<const float> rec = system_.links().Block(l, kClusterRecordSize);
        double num = 0, den = 0;
        for (int a = 0; a < 6; ++a) {
            const double h = rec[std::size_t(4 + a)];
            num += h * reflected_[c][std::size_t(a)];
            den += h * ct_.cube_area_[c][std::size_t(a)];
        }
        return den > 0 ? num / den : 0.0;
    }

    // `importance` taken back along a link out of a cluster, kept for its surfaces.
    void GatherAtSource(std::size_t link_index, double importance) {
        if (oriented_) {
            const auto it = std::lower_bound(
                by_link_.begin(), by_link_.end(), link_index,
                [&](std::uint32_t e, std::size_t link) { return out_[e].link < link; });
            WAVELUX_CHECK(it != by_link_.end() && out_[*it].link == link_index);
            out_[*it].importance += importance;
            return;
        }
        const std::size_t c = Cluster(system_.links().links()[link_index].source);
        const double area = ct_.info_[c].area;
        if (area > 0) even_[c] += importance / area;
    }

    std::size_t Cluster(NodeId node) const {
        WAVELUX_DCHECK(node >= ct_.first_cluster_ && node - ct_.first_cluster_ < ct_.info_.size());
        return node - ct_.first_cluster_;
    }
    bool IsClusterSource(const Link& l) const {
        return l.receiver != l.source && !system_.hierarchy().IsElement(l.source);
    }
    struct OutLink {
        Vec3f direction;          // from the source cluster toward the receiver
        float inv_projected = 0;  // 1 / P_C(direction)
        double importance = 0;    // gathered this sweep (per unit projected area in PushDown)
        std::uint32_t link = 0;   // index into the link store (its offsets are 32-bit too)
    };

    const RadiositySystem& system_;
    const ClusterTransport& ct_;
    bool oriented_;
    std::vector<std::uint32_t> out_first_;  // per cluster + 1: its range of out_
    std::vector<OutLink> out_;              // links out of clusters, grouped by source
    std::vector<std::uint32_t> by_link_;    // out_ entries in increasing link index
    std::vector<double> even_;              // per cluster: importance per unit area (isotropic)
    std::vector<float> coupling_;           // per link: unit coupling of the cluster links
    // Per cluster: Σ A (n·a)₊² r over its surfaces for the six axes (oriented), or Σ A r in
    // the first entry (isotropic).
    std::vector<std::array<double, 6>> reflected_;
};

std::unique_ptr<ModuleAdjoint> ClusterTransport::MakeAdjoint(const RadiositySystem& system,
                                                             ImportanceField& field) const {
    (void)field;
    return std::make_unique<Adjoint>(system, *this);
}

}  // namespace wavelux
