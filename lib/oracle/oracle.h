#pragma once
// Oracle: estimates the error of accepting a candidate link receiver ← source and says which
// end to subdivide if it is too large. The refiner compares the (dimensionless) error with ε
// and never knows which oracle it has. Implementations: FormFactorOracle and
// BrightnessOracle, KernelVariationOracle, KernelInterpolationOracle (wavelet bases) here;
// cluster and radiance oracles in their modules.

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

// How a radiosity error on a link is made dimensionless before it is compared with ε:
//   Radiance: error / largest emitted radiosity (every element counts the same);
//   Power:    error · A_receiver / total emitted power (large receivers count more, so big
//             interreflection links refine even when the scene has one small bright light).
enum class ErrorNorm : std::uint8_t { Radiance, Power };
ErrorNorm ParseErrorNorm(std::string_view name);  // "radiance" | "power"
const char* ToString(ErrorNorm norm);
// Applies `norm` to a radiosity error on a link into `receiver`.
double NormalizeError(const RadiositySystem& system, NodeId receiver, double radiosity_error,
                      ErrorNorm norm);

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

// Creates an oracle by name ("bf", "variation", "interpolation", "ff"); throws SettingsError
// for unknown names.
std::unique_ptr<Oracle> MakeOracle(std::string_view name, ErrorNorm norm = ErrorNorm::Power);

}  // namespace wavelux
