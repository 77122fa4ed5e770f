#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "radiance/glossy_transport.h"
#include "system/importance_field.h"
#include "system/radiosity_system.h"
#include "util/math.h"

namespace wavelux {

// The adjoint of Gather and Pull for the importance solve, transposed term by term. Forward, a
// link r ← s brings the irradiance H = K (B_s + π L_s(cell)) (the source cell's ∫cosθ dω-
// weighted mean of its full-grid radiance), binned bilinearly into r's incoming rows; Pull
// applies the BRDF table, L_g,r(k) += Σ_j f(j, k) in_r(j), pushes gathered radiance down
// unchanged and pulls it up area-weighted. So with ψ(k) the importance density of a node's
// π L(k) (its area mean over the leaves below, as the forward pull averages them), the link's
// irradiance is worth A_r (ρ_d ψ_B + Σ_q w_q R(j_q)), R(j) = Σ_k π f(j, k) ψ(k) the reflected
// importance of incoming row j; that importance goes to the source cell's bins with the share
// ∫cosθ dω(bin) / ∫cosθ dω(cell), as a density over the source's area, and what a node gathers
// passes down unchanged to its leaves, where the camera's direct importance joins it.
class GlossyTransport::Adjoint final : public ModuleAdjoint,
                                       public DirectionalAdjoint,
                                       public LinkAdjoint {
  public:
    Adjoint(const RadiositySystem& system, const GlossyTransport& gt) : system_(system), gt_(gt) {
        const std::size_t bins = gt.gathered_.size() / 3, slots = gt.cells_.slot_count();
        direct_.assign(bins, 0.0);
        psi_.assign(bins, 0.0);
        gathered_.assign(bins, 0.0);
        reflected_.assign(bins, 0.0);
        cell_gathered_.assign(gt.cells_.cell_count(), 0.0);
        uniform_.assign(slots, 0.0);
        total_.assign(slots, 0.0);
        for (NodeId root : gt.GlossyRoots())
            if (Slot(root) != kNoSlot) roots_.push_back(root);
        // What every sweep asks of the module's own links, looked up once: the receiver's
        // incoming rows and bilinear weights, and the source cell the link reads.
        const LinkStore& store = system.links();
        const std::vector<Link>& links = store.links();
        const LinkKind kind = gt.kind();
        link_rows_.assign(links.size(), LinkRows{});
        link_cell_.assign(links.size(), kNoCell);
        tbb::parallel_for(std::size_t(0), links.size(), [&](std::size_t i) {
            const Link& l = links[i];
            if (l.kind != kind) return;
            const std::span<const float> rec = store.Block(l, kRecordSize);
            if (const std::uint32_t slot = Slot(l.receiver); slot != kNoSlot) {
                const GlossySurface& sd = gt.surfaces_[system.hierarchy().Surface(l.receiver)];
                int rows[4];
                float w[4];
                if (UnpackIncomingRows(rec.data() + 1, sd.resolution, rows, w)) {
                    // Rows (j0, i0), (j0, i1), (j1, i0), (j1, i1): the first and the steps.
                    LinkRows& r = link_rows_[i];
                    r.first = std::uint16_t(rows[0]);
                    r.step_i = std::uint8_t(rows[1] - rows[0]);
                    r.step_j = std::uint16_t(rows[2] - rows[0]);
                    r.tx = w[1] + w[3];
                    r.ty = w[2] + w[3];
                }
            }
            std::uint32_t begin = 0, end = 0;
            if (!GlossyTransport::LinkCells(rec, &begin, &end)) return;
            // The cells of the source's own slot, which Gather() reads, when it reads one.
            const std::uint32_t slot = Slot(l.source);
            if (slot == kNoSlot) return;
            const std::uint32_t k = gt.cells_.CellIndex(slot, begin);
            if (gt.cells_.Range(slot, k).second >= end)
                link_cell_[i] = gt.cells_.first(slot) + k;
            else
                link_cell_[i] = kSeveralCells;
        });
        // Each table's largest channel per entry, the reflectance importance passes back with.
        for (const auto& table : gt.tables_) {
            std::vector<float>& largest = table_max_[table.get()];
            largest.resize(table->column.size());
            for (std::size_t e = 0; e < largest.size(); ++e)
                largest[e] = std::max(
                    {table->value[3 * e], table->value[3 * e + 1], table->value[3 * e + 2]});
        }
        cell_slot_.resize(gt.cells_.cell_count());
        for (std::uint32_t slot = 0; slot < slots; ++slot)
            for (std::uint32_t c = 0; c < gt.cells_.count(slot); ++c)
                cell_slot_[gt.cells_.first(slot) + c] = slot;
    }

    LinkAdjoint* link_adjoint() override { return this; }
    DirectionalAdjoint* directional_adjoint() override { return this; }

    // The module's own links: r ← s passes back ρ_d ψ_r plus, at a glossy receiver, its
    // directional reflection of light arriving along the link's direction, and a glossy source
    // takes the importance on the cell the link reads.
    void Transpose(std::size_t first, std::size_t count, ImportanceField& field) override {
        TransposeElementLinks(
            system_.links(), first, count, field,
            [&](std::size_t i, const Link& l) {
                return IsDirectional(l.receiver) ? LinkReceiverImportance(i) : 0.0;
            },
            [&](std::size_t i, const Link& l, double importance) {
                if (IsDirectional(l.source)) GatherAtSource(i, importance);
            });
    }

    bool IsDirectional(NodeId node) const override { return Slot(node) != kNoSlot; }

    void AddDirect(NodeId leaf, const Vec3& toward_eye, double density) override {
        const std::uint32_t slot = Slot(leaf);
        if (slot == kNoSlot) return;
        const int bin = gt_.Bin(system_.hierarchy().Surface(leaf), toward_eye);
        if (bin >= 0) direct_[Base(slot) + std::size_t(bin)] += density;
    }

    void BeginSweep() override {
        tbb::parallel_for(std::size_t(0), gt_.cells_.slot_count(), [&](std::size_t slot) {
            const BrdfTable& table = Table(std::uint32_t(slot));
            const std::size_t bins = table.bins(), base = Base(std::uint32_t(slot));
            const double* psi = psi_.data() + base;
            double* r = reflected_.data() + base;
            if (!(total_[slot] > 0)) {  // no importance (ψ ≥ 0): nothing to reflect back
                std::fill(r, r + bins, 0.0);
                return;
            }
            const float* largest = table_max_.at(&table).data();
            for (std::size_t row = 0; row < bins; ++row) {
                double sum = 0;
                for (std::uint32_t e = table.row_offset[row]; e < table.row_offset[row + 1]; ++e)
                    sum += double(largest[e]) * psi[table.column[e]];
                r[row] = kPi * sum;
            }
        });
    }

    double ReceiverImportance(NodeId node, const Vec3& toward_source) const override {
        const std::uint32_t slot = Slot(node);
        if (slot == kNoSlot) return 0;
        const GlossySurface& sd = gt_.surfaces_[system_.hierarchy().Surface(node)];
        int rows[4];
        float w[4];
        if (!IncomingRows(sd.frame.ToLocal(toward_source), sd.resolution, rows, w)) return 0;
        const double* r = reflected_.data() + Base(slot);
        double sum = 0;
        for (int q = 0; q < 4; ++q) sum += double(w[q]) * r[rows[q]];
        return sum;
    }

    // ReceiverImportance() of the receiver of link `link_index` along its record's direction.
    double LinkReceiverImportance(std::size_t link_index) const {
        const LinkRows& rows = link_rows_[link_index];
        if (!(rows.tx >= 0)) return 0;
        const double* r = reflected_.data() +
                          Base(Slot(system_.links().links()[link_index].receiver)) + rows.first;
        const double tx = rows.tx, ty = rows.ty;
        return (1 - ty) * ((1 - tx) * r[0] + tx * r[rows.step_i]) +
               ty * ((1 - tx) * r[rows.step_j] + tx * r[rows.step_j + rows.step_i]);
    }

    double MeanReceiverImportance(NodeId node) const override {
        const std::uint32_t slot = Slot(node);
        if (slot == kNoSlot) return 0;
        const BrdfTable& table = *gt_.surfaces_[system_.hierarchy().Surface(node)].table;
        const double* r = reflected_.data() + Base(slot);
        double sum = 0;
        for (std::size_t j = 0; j < table.projected.size(); ++j) sum += table.projected[j] * r[j];
        return sum / kPi;
    }

    // `importance` on the source cell link `link_index` reads.
    void GatherAtSource(std::size_t link_index, double importance) {
        const std::uint32_t cell = link_cell_[link_index];
        if (cell == kNoCell) return;
        if (cell != kSeveralCells) {
            const double area = system_.hierarchy().node(gt_.cells_.node(cell_slot_[cell])).area;
            if (area > 0) cell_gathered_[cell] += importance / area;
            return;
        }
        // A block of source cells, weighted as Gather() weighs them.
        const LinkStore& store = system_.links();
        const Link& l = store.links()[link_index];
        std::uint32_t begin = 0, end = 0;
        GlossyTransport::LinkCells(store.Block(l, kRecordSize), &begin, &end);
        const std::uint32_t slot = Slot(l.source);
        const double area = system_.hierarchy().node(l.source).area;
        if (!(area > 0)) return;
        const std::uint32_t first = gt_.cells_.first(slot);
        gt_.cells_.ForEachCellOver(slot, Table(slot), begin, end, [&](std::uint32_t k, double w) {
            cell_gathered_[first + k] += w * importance / area;
        });
    }

    void GatherToward(NodeId node, const Vec3& direction, double importance) override {
        // As OutgoingRadiance() reads it: a leaf's full-grid bin, an inner node's cell.
        const std::uint32_t slot = Slot(node);
        const Hierarchy& h = system_.hierarchy();
        const double area = h.node(node).area;
        if (slot == kNoSlot || !(area > 0)) return;
        const int bin = gt_.Bin(h.Surface(node), direction);
        if (bin < 0) return;
        if (h.node(node).IsLeaf()) {
            gathered_[Base(slot) + std::size_t(bin)] += importance / area;
        } else {
            const BrdfTable& table = *gt_.surfaces_[h.Surface(node)].table;
            cell_gathered_[gt_.cells_.first(slot) +
                           gt_.cells_.CellIndex(slot, table.morton[std::size_t(bin)])] +=
                importance / area;
        }
    }

    void GatherUniform(NodeId node, double importance) override {
        const std::uint32_t slot = Slot(node);
        const double area = system_.hierarchy().node(node).area;
        if (slot != kNoSlot && area > 0) uniform_[slot] += importance / area;
    }

    std::pair<double, double> EndSweep() override {
        const Hierarchy& h = system_.hierarchy();
        std::vector<double> change(roots_.size(), 0.0), scale(roots_.size(), 0.0);
        tbb::parallel_for(std::size_t(0), roots_.size(), [&](std::size_t i) {
            const BrdfTable& table = *gt_.surfaces_[roots_[i]].table;
            const std::size_t bins = table.bins();
            const std::size_t levels = std::size_t(h.MaxLevel(roots_[i])) + 1;
            // Per tree level, as in ForEachFineRadiance(): what a node passes down (row l + 1)
            // and its pulled importance (row l).
            std::vector<double> pushed((levels + 1) * bins, 0.0), pulled(levels * bins);
            auto recurse = [&](auto&& self, NodeId node) -> void {
                const std::uint32_t slot = Slot(node);
                const std::size_t base = Base(slot), level = h.node(node).level;
                double* g = gathered_.data() + base;
                // The cells' importance to their bins by ∫cosθ dω, and the spread one.
                const std::size_t first = gt_.cells_.first(slot), count = gt_.cells_.count(slot);
                for (std::size_t c = 0; c < count; ++c) {
                    const double v = cell_gathered_[first + c];
                    if (v == 0) continue;
                    const auto [begin, end] = gt_.cells_.Range(slot, c);
                    double weight = 0;
                    for (std::size_t m = begin; m < end; ++m)
                        weight += table.projected[table.bin_of_morton[m]];
                    if (!(weight > 0)) continue;
                    for (std::size_t m = begin; m < end; ++m) {
                        const std::size_t b = table.bin_of_morton[m];
                        g[b] += v * table.projected[b] / weight;
                    }
                    cell_gathered_[first + c] = 0;
                }
                if (uniform_[slot] != 0) {
                    for (std::size_t b = 0; b < bins; ++b)
                        g[b] += uniform_[slot] * table.projected[b] / kPi;
                    uniform_[slot] = 0;
                }
                const double* above = pushed.data() + level * bins;
                double* total = pushed.data() + (level + 1) * bins;
                for (std::size_t b = 0; b < bins; ++b) total[b] = above[b] + g[b];
                double* psi = pulled.data() + level * bins;
                if (h.node(node).IsLeaf()) {
                    const double* direct = direct_.data() + base;
                    for (std::size_t b = 0; b < bins; ++b) {
                        psi[b] = direct[b] + total[b];
                        // In the units of the weights (ψ π / ∫cosθ dω), comparable with ψ_B.
                        scale[i] = std::max(scale[i], total[b] * kPi / table.projected[b]);
                    }
                } else {
                    const double area = h.node(node).area;
                    std::fill(psi, psi + bins, 0.0);
                    for (NodeId child : h.Children(node)) {
                        // Only nodes the module has synced take part (Pull() syncs them all).
                        if (Slot(child) == kNoSlot) continue;
                        self(self, child);
                        const double w = area > 0 ? h.node(child).area / area : 0.25;
                        const double* pc = pulled.data() + (level + 1) * bins;
                        for (std::size_t b = 0; b < bins; ++b) psi[b] += w * pc[b];
                    }
                }
                double* kept = psi_.data() + base;
                double sum = 0;
                for (std::size_t b = 0; b < bins; ++b) {
                    change[i] =
                        std::max(change[i], std::abs(psi[b] - kept[b]) * kPi / table.projected[b]);
                    kept[b] = psi[b];
                    sum += psi[b];
                }
                total_[slot] = sum;
                std::fill(g, g + bins, 0.0);
            };
            recurse(recurse, roots_[i]);
        });
        if (roots_.empty()) return {0.0, 0.0};
        return {*std::max_element(change.begin(), change.end()),
                *std::max_element(scale.begin(), scale.end())};
    }

    double TotalImportance(NodeId node) const override {
        const std::uint32_t slot = Slot(node);
        return slot == kNoSlot ? 0.0 : total_[slot];
    }

    std::vector<float> BinWeights(double mean) const override {
        std::vector<float> out(psi_.size(), 0.0f);
        if (!(mean > 0)) return out;
        for (std::uint32_t slot = 0; slot < gt_.cells_.slot_count(); ++slot) {
            const BrdfTable& table = Table(slot);
            const std::size_t base = Base(slot);
            for (std::size_t b = 0; b < table.projected.size(); ++b)
                out[base + b] = float(psi_[base + b] * kPi / (table.projected[b] * mean));
        }
        return out;
    }

  private:
    std::uint32_t Slot(NodeId node) const { return gt_.cells_.slot(node); }
    const BrdfTable& Table(std::uint32_t slot) const {
        return *gt_.surfaces_[system_.hierarchy().Surface(gt_.cells_.node(slot))].table;
    }
    std::size_t Base(std::uint32_t slot) const { return gt_.offset_[slot] / 3; }

    const RadiositySystem& system_;
    const GlossyTransport& gt_;
    std::vector<NodeId> roots_;  // glossy surface roots
    // Per slot × bins of its surface's grid (at offset_ / 3): the camera's direct importance,
    // the importance density ψ, what links gathered this sweep, the reflected importance R.
    std::vector<double> direct_, psi_, gathered_, reflected_;
    std::vector<double> cell_gathered_;  // per cell: density gathered on the cell's mean
    std::vector<double> uniform_;        // per slot: density spread over all directions
    std::vector<double> total_;          // per slot: Σ_bins ψ
    // Per link of the module's own (others unused): the receiver's incoming rows and weights
    // (valid when it is glossy and the light comes from above it) and the source cell read.
    struct LinkRows {
        float tx = -1, ty = 0;  // bilinear weights along i and j; tx < 0: none
        std::uint16_t first = 0, step_j = 0;
        std::uint8_t step_i = 0;
    };
    static constexpr std::uint32_t kNoCell = 0xffffffffu;
    static constexpr std::uint32_t kSeveralCells = 0xfffffffeu;
    std::vector<LinkRows> link_rows_;
    std::vector<std::uint32_t> link_cell_;
    std::vector<std::uint32_t> cell_slot_;  // per cell: its slot
    std::map<const BrdfTable*, std::vector<float>> table_max_;
};

std::unique_ptr<ModuleAdjoint> GlossyTransport::MakeAdjoint(const RadiositySystem& system,
                                                            ImportanceField& field) const {
    (void)field;
    return std::make_unique<Adjoint>(system, *this);
}

}  // namespace wavelux
