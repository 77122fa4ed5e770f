#include "oracle/oracle.h"

#include <algorithm>
#include <string>

#include "oracle/form_factor_oracle.h"
#include "oracle/kernel_interpolation_oracle.h"
#include "system/radiosity_system.h"

namespace wavelux {

const char* ToString(OracleKind kind) {
    switch (kind) {
        case OracleKind::Bf:
            return "bf";
        case OracleKind::Variation:
            return "variation";
        case OracleKind::Interpolation:
            return "interpolation";
        case OracleKind::FormFactor:
            return "ff";
    }
    return "?";
}

std::unique_ptr<Oracle> MakeOracle(OracleKind kind, ErrorNorm norm) {
    switch (kind) {
        case OracleKind::Variation:
            return std::make_unique<KernelVariationOracle>(norm);
        case OracleKind::Bf:
            return std::make_unique<BrightnessOracle>(norm);
        case OracleKind::FormFactor:
            return std::make_unique<FormFactorOracle>();
        case OracleKind::Interpolation:
            return std::make_unique<KernelInterpolationOracle>(norm);
    }
    return nullptr;
}

}  // namespace wavelux
