#include "util/check.h"

#include <fmt/format.h>

namespace wavelux::detail {

void CheckFailed(const char* file, int line, const std::string& what) {
    throw InternalError(fmt::format("{}:{}: check failed: {}", file, line, what));
}

}  // namespace wavelux::detail
