#pragma once
// DirectionalCells: the glossy radiance of each glossy element (a slot) as a truncated 2D Haar
// tree over its surface's n × n grid (radiance/brdf_table.h): piecewise constant on the leaf
// cells of a quadtree over the hemisphere square. A slot's cells are kept as their first Morton
// codes in increasing order, the first 0; a cell is the range of codes up to the next cell's
// start (the last up to the grid's bins), so a cell's size is a power of four and it splits
// into four quarters. Each cell holds its RGB radiance: the ∫cosθ dω-weighted mean of the
// full-grid radiance over its bins, which keeps the reflected power exactly.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "radiance/brdf_table.h"
#include "util/rgb.h"

namespace wavelux {

class DirectionalCells {
  public:
    static constexpr std::uint32_t kNoSlot = 0xffffffffu;

    // --- slots ---------------------------------------------------------------------------
    // Nodes [0, node_count()) are known; those of them with a slot are the glossy elements.
    std::size_t node_count() const { return slot_.size(); }
    // Extends the known nodes to `nodes`, the new ones without a slot.
    void ResizeNodes(std::size_t nodes) { slot_.resize(nodes, kNoSlot); }
    std::uint32_t slot(NodeId node) const { return node < slot_.size() ? slot_[node] : kNoSlot; }
    // Slot of `node`, or of its nearest known ancestor when `node` is not known yet.
    std::uint32_t SlotOf(const Hierarchy& h, NodeId node) const;
    std::size_t slot_count() const { return slot_node_.size(); }
    NodeId node(std::uint32_t slot) const { return slot_node_[slot]; }
    std::uint32_t bins(std::uint32_t slot) const { return slot_bins_[slot]; }

    // New slots for `node` on a grid of `bins` bins: `n` × n equal cells, dark; the cells and
    // radiance of slot `parent`; or slot `parent`'s radiance restricted to `n` × n equal cells.
    std::uint32_t AddStartGrid(NodeId node, std::size_t bins, int n);
    std::uint32_t AddInherited(NodeId node, std::uint32_t parent);
    std::uint32_t AddRestricted(NodeId node, const BrdfTable& table, std::uint32_t parent, int n);

    // --- cells ---------------------------------------------------------------------------
    std::size_t cell_count() const { return cell_start_.size(); }
    std::size_t coefficient_count() const { return radiance_.size(); }
    // Index of slot `slot`'s first cell among all cells, and its number of cells.
    std::uint32_t first(std::uint32_t slot) const { return cell_first_[slot]; }
    std::uint32_t count(std::uint32_t slot) const { return cell_count_[slot]; }
    std::span<const std::uint16_t> starts(std::uint32_t slot) const {
        return {cell_start_.data() + cell_first_[slot], cell_count_[slot]};
    }
    // Morton codes [begin, end) of cell `k` of `slot`.
    std::pair<std::size_t, std::size_t> Range(std::uint32_t slot, std::size_t k) const;
    // The cell of `slot` (relative to its first) holding Morton code `code`.
    std::uint32_t CellIndex(std::uint32_t slot, std::uint32_t code) const;
    // The radiance (RGB) of the cell of `slot` holding Morton code `code`.
    const float* RadianceAt(std::uint32_t slot, std::uint32_t code) const {
        return radiance_.data() + (std::size_t(cell_first_[slot]) + CellIndex(slot, code)) * 3;
    }
    // The radiance of `slot`'s cells, cells × 3.
    float* radiance(std::uint32_t slot) { return radiance_.data() + std::size_t(first(slot)) * 3; }
    const float* radiance(std::uint32_t slot) const {
        return radiance_.data() + std::size_t(first(slot)) * 3;
    }
    void ZeroRadiance();

    // Calls visit(k, weight) for each cell k (relative to the slot's first) of `slot` that
    // overlaps Morton codes [begin, end), weight its share of the range's ∫cosθ dω; the
    // weighted cell radiances sum to the range's ∫cosθ dω-weighted mean radiance.
    template <typename Visit>
    void ForEachCellOver(std::uint32_t slot, const BrdfTable& table, std::uint32_t begin,
                         std::uint32_t end, Visit&& visit) const {
        const double total = table.ProjectedOver(begin, end);
        if (!(total > 0)) return;
        for (std::uint32_t k = CellIndex(slot, begin); k < count(slot); ++k) {
            const auto [cb, ce] = Range(slot, k);
            if (cb >= end) break;
            const std::size_t lo = std::max<std::size_t>(cb, begin),
                              hi = std::min<std::size_t>(ce, end);
            visit(k, table.ProjectedOver(lo, hi) / total);
        }
    }
    // The radiance of `slot` on its full grid, row-major bins × 3.
    void Expand(std::uint32_t slot, const BrdfTable& table, std::vector<float>& fine) const;
    // Σ over the cells of `slot` of (Σ_bins weights[bin]) · radiance, RGB.
    Rgb Integrate(std::uint32_t slot, const BrdfTable& table,
                  const std::vector<float>& weights) const;
    // The cells of `slot`, each split into quarters, recursively, while π · max_bins max_channel
    // |fine − cell mean| · w · scale exceeds `eps`, with w the largest of `by_bin` (per
    // row-major bin) over the cell, or 1 without it. Appends the start codes to `out`.
    void Split(std::uint32_t slot, const BrdfTable& table, const float* fine, const float* by_bin,
               double scale, double eps, std::vector<std::uint16_t>& out) const;
    // Replaces every slot's cells and radiance by starts[slot] and values[slot] (cells × 3).
    void Assign(const std::vector<std::vector<std::uint16_t>>& starts,
                const std::vector<std::vector<float>>& values);

    std::size_t MemoryBytes() const;

  private:
    std::uint32_t Append(NodeId node, std::size_t bins, std::size_t cells);
    // The cell holding the first code of each of the grid's top-level blocks.
    void IndexBlocks(std::uint32_t slot);

    std::vector<std::uint32_t> slot_;        // per node
    std::vector<NodeId> slot_node_;          // per slot
    std::vector<std::uint32_t> cell_first_;  // per slot: first cell in cell_start_
    std::vector<std::uint32_t> cell_count_;  // per slot
    std::vector<std::uint16_t> slot_bins_;   // per slot: bins of its surface's grid
    // Per slot, kBlocks entries: the cell holding the first code of each of the grid's 4 × 4
    // top-level blocks (fewer blocks on grids below 4 × 4).
    static constexpr std::uint32_t kBlocks = 16;
    std::vector<std::uint16_t> block_cell_;
    std::vector<std::uint16_t> cell_start_;  // per cell: first Morton code
    std::vector<float> radiance_;            // per cell × 3
};

// The ∫cosθ dω-weighted mean of `fine` (row-major bins × 3) over Morton codes [begin, end).
void CellMean(const BrdfTable& table, const float* fine, std::size_t begin, std::size_t end,
              double mean[3]);
// The Haar projection of `fine` (row-major bins × 3) on Morton-ordered cells `starts`: each
// cell's CellMean(), written to `out` (cells × 3).
void RestrictToCells(const BrdfTable& table, const float* fine,
                     std::span<const std::uint16_t> starts, float* out);

}  // namespace wavelux
