#include "system/error_norm.h"

#include <algorithm>
#include <string>

#include "system/radiosity_system.h"

namespace wavelux {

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

}  // namespace wavelux
