#pragma once
// Oracle: estimates the error of accepting a candidate link receiver ← source and says which
// end to subdivide if it is too large. The refiner compares the (dimensionless) error with ε
// and never knows which oracle it has. Implementations: FormFactorOracle and
// BrightnessOracle, KernelVariationOracle, KernelInterpolationOracle (wavelet bases) here;
// cluster and radiance oracles in their modules.

#include <memory>
#include <string_view>

#include "hierarchy/node.h"
#include "system/error_norm.h"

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
    // Error of a link the refiner found partly occluded (0 < visibility < 1, the estimated
    // visible fraction), compared with ε · partial_visibility_scale. A shadow boundary inside
    // the link is a discontinuity no basis on the element represents, so oracles whose
    // Estimate() measures smoothness return a bound on the whole transfer here; the default
    // is Estimate()'s error.
    virtual double PartiallyVisibleError(const RadiositySystem& system, NodeId receiver,
                                         NodeId source, const OracleEstimate& estimate,
                                         double visibility) const {
        (void)system, (void)receiver, (void)source, (void)visibility;
        return estimate.error;
    }
};

// The element oracles: bf (BrightnessOracle), variation (KernelVariationOracle),
// interpolation (KernelInterpolationOracle), ff (FormFactorOracle).
enum class OracleKind : std::uint8_t { Bf, Variation, Interpolation, FormFactor };
inline constexpr int kOracleKindCount = 4;
const char* ToString(OracleKind kind);  // "bf", "variation", "interpolation", "ff"
std::unique_ptr<Oracle> MakeOracle(OracleKind kind, ErrorNorm norm = ErrorNorm::Power);

}  // namespace wavelux
