#pragma once
// Helpers of the convergence tests (3D and flatland): uniform refinement of one receiver
// linked whole to one source, and the least-squares slope of log error over log h.

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "kernel/quadrature.h"
#include "solver/gather_push_pull.h"
#include "system/radiosity_system.h"

namespace wavelux::test {

// Splits every leaf in `leaves` once (replacing them by their children), then links each new
// leaf to `source` (node id and its polygon) with full visibility and gathers. The receiver's
// E is then the projection of the source's transfer onto each leaf's basis.
inline void RefineAndLinkToSource(RadiositySystem& sys, std::vector<NodeId>& leaves, NodeId source,
                                  const Polygon& source_shape) {
    std::vector<NodeId> next;
    for (NodeId l : leaves) {
        sys.hierarchy().Subdivide(l);
        for (NodeId c : sys.hierarchy().Children(l)) next.push_back(c);
    }
    leaves.swap(next);
    sys.SyncSolutionSize();
    sys.ResetToEmission();
    const Basis& basis = sys.basis();
    const std::size_t block_size = std::size_t(basis.size() * basis.size());
    std::vector<Link> links;
    std::vector<float> coupling;
    std::vector<QuadraturePoint> pts;
    for (NodeId l : leaves) {
        const Polygon rp = sys.hierarchy().shape(l).ToPolygon();
        pts.clear();
        AppendPolygonRule(rp, basis.CouplingOrder(rp, source_shape), pts);
        std::vector<float> vis(pts.size(), 1.0f), block(block_size);
        basis.Coupling(rp, rp.Normal(), source_shape, source_shape.Normal(), pts, vis, block);
        Link link;
        link.receiver = l;
        link.source = source;
        link.block = std::uint32_t(coupling.size());
        coupling.insert(coupling.end(), block.begin(), block.end());
        links.push_back(link);
    }
    sys.links().Assign(std::move(links), std::move(coupling), sys.hierarchy().size());
    GatherAll(sys);
}

// Least-squares slope of y over x, using the points from index `first` on.
inline double LeastSquaresSlope(const std::vector<double>& x, const std::vector<double>& y,
                                std::size_t first) {
    double mx = 0, my = 0;
    const double n = double(x.size() - first);
    for (std::size_t i = first; i < x.size(); ++i) mx += x[i], my += y[i];
    mx /= n, my /= n;
    double sxy = 0, sxx = 0;
    for (std::size_t i = first; i < x.size(); ++i) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
    }
    return sxy / sxx;
}

}  // namespace wavelux::test
