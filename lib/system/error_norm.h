#pragma once
// How a radiosity error on a link is made dimensionless before an oracle compares it with ε:
//   Radiance: error / largest emitted radiosity (every element counts the same);
//   Power:    error · A_receiver / total emitted power (large receivers count more, so big
//             interreflection links refine even when the scene has one small bright light).

#include <cstdint>
#include <string_view>

#include "hierarchy/node.h"

namespace wavelux {

class RadiositySystem;

enum class ErrorNorm : std::uint8_t { Radiance, Power };
const char* ToString(ErrorNorm norm);  // "radiance" | "power"

// Applies `norm` to a radiosity error on a link into `receiver` (linear in the error).
double NormalizeError(const RadiositySystem& system, NodeId receiver, double radiosity_error,
                      ErrorNorm norm);

}  // namespace wavelux
