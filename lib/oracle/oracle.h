#pragma once
// Oracle: estimates the error of accepting a candidate link receiver ← source and says which
// end to subdivide if it is too large. The refiner compares the (dimensionless) error with ε
// and never knows which oracle it has. Implementations: FormFactorOracle and
// BrightnessOracle here; wavelet, cluster and radiance oracles in their modules.

#include <memory>
#include <string_view>

#include "hierarchy/node.h"

namespace wavelux {

class RadiositySystem;

enum class SplitEnd : std::uint8_t { Receiver, Source };

struct OracleEstimate {
    double error = 0;  // compared against ε by the refiner
    SplitEnd preferred = SplitEnd::Receiver;
};

class Oracle {
public:
    virtual ~Oracle() = default;
    virtual std::string_view name() const = 0;
    // Must be thread-safe: the refiner calls it from many threads at once.
    virtual OracleEstimate Estimate(const RadiositySystem& system, NodeId receiver,
                                    NodeId source) const = 0;
};

// Creates an oracle by name ("bf", "ff"); throws SettingsError for unknown names.
std::unique_ptr<Oracle> MakeOracle(std::string_view name);

}  // namespace wavelux
