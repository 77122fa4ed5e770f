#include "radiance/directional_cells.h"

#include <algorithm>
#include <cmath>

#include "util/math.h"

namespace wavelux {

std::uint32_t DirectionalCells::SlotOf(const Hierarchy& h, NodeId node) const {
    while (node != kNoNode) {
        if (node < slot_.size()) return slot_[node];
        node = h.node(node).parent;
    }
    return kNoSlot;
}

std::uint32_t DirectionalCells::Append(NodeId node, std::size_t bins, std::size_t cells) {
    const auto slot = std::uint32_t(slot_node_.size());
    slot_[node] = slot;
    slot_node_.push_back(node);
    cell_first_.push_back(std::uint32_t(cell_start_.size()));
    cell_count_.push_back(std::uint32_t(cells));
    slot_bins_.push_back(std::uint16_t(bins));
    cell_start_.resize(cell_start_.size() + cells);
    radiance_.resize(radiance_.size() + cells * 3, 0.0f);
    block_cell_.resize(slot_bins_.size() * kBlocks);
    return slot;
}

std::uint32_t DirectionalCells::AddStartGrid(NodeId node, std::size_t bins, int n) {
    const std::size_t cells = std::size_t(GridBins(n)), size = bins / cells;
    const std::uint32_t slot = Append(node, bins, cells);
    std::uint16_t* start = cell_start_.data() + first(slot);
    for (std::size_t k = 0; k < cells; ++k) start[k] = std::uint16_t(k * size);
    IndexBlocks(slot);
    return slot;
}

std::uint32_t DirectionalCells::AddInherited(NodeId node, std::uint32_t parent) {
    const std::uint32_t slot = Append(node, bins(parent), count(parent));
    std::copy_n(cell_start_.data() + first(parent), count(parent),
                cell_start_.data() + first(slot));
    std::copy_n(radiance(parent), std::size_t(count(parent)) * 3, radiance(slot));
    IndexBlocks(slot);
    return slot;
}

std::uint32_t DirectionalCells::AddRestricted(NodeId node, const BrdfTable& table,
                                              std::uint32_t parent, int n) {
    std::vector<float> fine;
    Expand(parent, table, fine);
    const std::uint32_t slot = AddStartGrid(node, bins(parent), n);
    RestrictToCells(table, fine.data(), starts(slot), radiance(slot));
    return slot;
}

void DirectionalCells::IndexBlocks(std::uint32_t slot) {
    const std::uint32_t bins = slot_bins_[slot], blocks = std::min(kBlocks, bins);
    const std::uint32_t size = bins / blocks, count = cell_count_[slot];
    const std::uint16_t* starts = cell_start_.data() + cell_first_[slot];
    std::uint16_t* index = block_cell_.data() + std::size_t(slot) * kBlocks;
    for (std::uint32_t b = 0, cell = 0; b < blocks; ++b) {
        while (cell + 1 < count && starts[cell + 1] <= b * size) ++cell;
        index[b] = std::uint16_t(cell);
    }
}

std::pair<std::size_t, std::size_t> DirectionalCells::Range(std::uint32_t slot,
                                                            std::size_t k) const {
    const std::size_t first = cell_first_[slot], count = cell_count_[slot];
    return {cell_start_[first + k], k + 1 < count ? cell_start_[first + k + 1] : slot_bins_[slot]};
}

std::uint32_t DirectionalCells::CellIndex(std::uint32_t slot, std::uint32_t code) const {
    const std::uint32_t bins = slot_bins_[slot], count = cell_count_[slot];
    if (count == bins) return code;  // the full grid
    const std::uint32_t blocks = std::min(kBlocks, bins), size = bins / blocks;
    const std::uint32_t b = code / size;
    const std::uint16_t* index = block_cell_.data() + std::size_t(slot) * kBlocks;
    const std::uint32_t lo = index[b], hi = b + 1 < blocks ? index[b + 1] + 1u : count;
    if (hi - lo == 1) return lo;
    const std::uint16_t* starts = cell_start_.data() + cell_first_[slot];
    return std::uint32_t(std::upper_bound(starts + lo, starts + std::min(hi, count), code) -
                         starts) -
           1;
}

void DirectionalCells::ZeroRadiance() {
    std::fill(radiance_.begin(), radiance_.end(), 0.0f);
}

void DirectionalCells::Expand(std::uint32_t slot, const BrdfTable& table,
                              std::vector<float>& fine) const {
    fine.resize(table.bins() * 3);
    const float* v = radiance(slot);
    for (std::size_t k = 0; k < count(slot); ++k, v += 3) {
        const auto [begin, end] = Range(slot, k);
        for (std::size_t m = begin; m < end; ++m)
            std::copy(v, v + 3, fine.data() + std::size_t(table.bin_of_morton[m]) * 3);
    }
}

Rgb DirectionalCells::Integrate(std::uint32_t slot, const BrdfTable& table,
                                const std::vector<float>& weights) const {
    double sum[3] = {0, 0, 0};
    const float* L = radiance(slot);
    for (std::size_t k = 0; k < count(slot); ++k, L += 3) {
        const auto [begin, end] = Range(slot, k);
        double weight = 0;
        for (std::size_t m = begin; m < end; ++m) weight += weights[table.bin_of_morton[m]];
        for (int c = 0; c < 3; ++c) sum[c] += weight * L[c];
    }
    return {float(sum[0]), float(sum[1]), float(sum[2])};
}

void DirectionalCells::Split(std::uint32_t slot, const BrdfTable& table, const float* fine,
                             const float* by_bin, double scale, double eps,
                             std::vector<std::uint16_t>& out) const {
    auto split = [&](auto&& self, std::size_t begin, std::size_t end) -> void {
        if (end - begin > 1) {
            double mean[3];
            CellMean(table, fine, begin, end, mean);
            // The largest radiance error of the cell's mean, as a radiosity (π L), and the
            // largest importance weight of the cell's directions.
            double error = 0, weight = by_bin ? 0.0 : 1.0;
            for (std::size_t m = begin; m < end; ++m) {
                const std::size_t b = table.bin_of_morton[m];
                for (int c = 0; c < 3; ++c)
                    error = std::max(error, std::abs(double(fine[b * 3 + c]) - mean[c]));
                if (by_bin) weight = std::max(weight, double(by_bin[b]));
            }
            error *= kPi * weight;
            if (error * scale > eps) {
                const std::size_t quarter = (end - begin) / 4;
                for (std::size_t q = 0; q < 4; ++q)
                    self(self, begin + q * quarter, begin + (q + 1) * quarter);
                return;
            }
        }
        out.push_back(std::uint16_t(begin));
    };
    for (std::size_t k = 0; k < count(slot); ++k) {
        const auto [begin, end] = Range(slot, k);
        split(split, begin, end);
    }
}

void DirectionalCells::Assign(const std::vector<std::vector<std::uint16_t>>& starts,
                              const std::vector<std::vector<float>>& values) {
    cell_start_.clear();
    radiance_.clear();
    for (std::size_t slot = 0; slot < slot_node_.size(); ++slot) {
        cell_first_[slot] = std::uint32_t(cell_start_.size());
        cell_count_[slot] = std::uint32_t(starts[slot].size());
        cell_start_.insert(cell_start_.end(), starts[slot].begin(), starts[slot].end());
        radiance_.insert(radiance_.end(), values[slot].begin(), values[slot].end());
        IndexBlocks(std::uint32_t(slot));
    }
}

std::size_t DirectionalCells::MemoryBytes() const {
    return radiance_.size() * sizeof(float) +
           (slot_.size() + cell_first_.size() + cell_count_.size()) * sizeof(std::uint32_t) +
           (cell_start_.size() + slot_bins_.size() + block_cell_.size()) * sizeof(std::uint16_t) +
           slot_node_.size() * sizeof(NodeId);
}

void CellMean(const BrdfTable& table, const float* fine, std::size_t begin, std::size_t end,
              double mean[3]) {
    double weight = 0;
    mean[0] = mean[1] = mean[2] = 0;
    for (std::size_t m = begin; m < end; ++m) {
        const std::size_t b = table.bin_of_morton[m];
        const double w = table.projected[b];
        weight += w;
        for (int c = 0; c < 3; ++c) mean[c] += w * fine[b * 3 + std::size_t(c)];
    }
    for (int c = 0; c < 3; ++c) mean[c] = weight > 0 ? mean[c] / weight : 0;
}

void RestrictToCells(const BrdfTable& table, const float* fine,
                     std::span<const std::uint16_t> starts, float* out) {
    const std::size_t bins = table.bins();
    for (std::size_t k = 0; k < starts.size(); ++k) {
        double mean[3];
        CellMean(table, fine, starts[k], k + 1 < starts.size() ? starts[k + 1] : bins, mean);
        for (int c = 0; c < 3; ++c) out[k * 3 + std::size_t(c)] = float(mean[c]);
    }
}

}  // namespace wavelux
