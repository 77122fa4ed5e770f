#include "oracle/oracle.h"

#include <algorithm>
#include <string>

#include "oracle/form_factor_oracle.h"
#include "oracle/kernel_interpolation_oracle.h"
#include "solver/system.h"
#include "util/error.h"

namespace wavelux {

ErrorNorm ParseErrorNorm(std::string_view name) {
    if (name == "radiance") return ErrorNorm::Radiance;
    if (name == "power") return ErrorNorm::Power;
    throw SettingsError("unknown error norm '" + std::string(name) +
                        "' (available: power, radiance)");
}

const char* ToString(ErrorNorm norm) {
    return norm == ErrorNorm::Power ? "power" : "radiance";
}

double NormalizeError(const RadiositySystem& system, NodeId receiver, double radiosity_error,
                      ErrorNorm norm) {
    if (norm == ErrorNorm::Radiance)
        return radiosity_error / std::max(1e-30, double(system.MaxEmittedRadiosity()));
    return radiosity_error * double(system.hierarchy().node(receiver).area) /
           std::max(1e-300, system.EmittedPower());
}

std::unique_ptr<Oracle> MakeOracle(std::string_view name, ErrorNorm norm) {
    if (name == "variation") return std::make_unique<KernelVariationOracle>(norm);
    if (name == "bf") return std::make_unique<BrightnessOracle>(norm);
    if (name == "ff") return std::make_unique<FormFactorOracle>();
    if (name == "interpolation") return std::make_unique<KernelInterpolationOracle>(norm);
    throw SettingsError("unknown oracle '" + std::string(name) +
                        "' (available: bf, variation, interpolation, ff)");
}

}  // namespace wavelux
