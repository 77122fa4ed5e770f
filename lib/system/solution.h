#pragma once
// Solution: the coefficients of a solve on every node of the hierarchy.

#include <cstddef>
#include <span>
#include <vector>

#include "hierarchy/node.h"
#include "util/rgb.h"

namespace wavelux {

// Coefficients on every node: radiosity B and gathered irradiance E (as radiosity reaching
// the element before reflection, E = Σ K·B_source), basis-size coefficients per channel.
struct Solution {
    int basis_size = 1;
    std::vector<float> B, E;

    int stride() const { return 3 * basis_size; }
    void Resize(std::size_t nodes) {
        B.resize(nodes * std::size_t(stride()), 0.0f);
        E.resize(nodes * std::size_t(stride()), 0.0f);
    }
    std::span<float> Bc(NodeId n, int channel) {
        return {B.data() + std::size_t(n) * stride() + channel * basis_size,
                std::size_t(basis_size)};
    }
    std::span<const float> Bc(NodeId n, int channel) const {
        return {B.data() + std::size_t(n) * stride() + channel * basis_size,
                std::size_t(basis_size)};
    }
    std::span<float> Ec(NodeId n, int channel) {
        return {E.data() + std::size_t(n) * stride() + channel * basis_size,
                std::size_t(basis_size)};
    }
    std::span<const float> Ec(NodeId n, int channel) const {
        return {E.data() + std::size_t(n) * stride() + channel * basis_size,
                std::size_t(basis_size)};
    }
    // Average radiosity of a node (coefficient 0 of each channel).
    Rgb Average(NodeId n) const {
        const float* b = B.data() + std::size_t(n) * stride();
        return {b[0], b[basis_size], b[2 * basis_size]};
    }
};

}  // namespace wavelux
