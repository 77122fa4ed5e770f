#pragma once
// Always-on invariant checks (programmer errors, not bad input). A failed CHECK throws
// InternalError with both operands printed; DCHECK compiles away in release builds.

#include <sstream>
#include <stdexcept>
#include <string>

namespace wavelux {

class InternalError : public std::logic_error {
  public:
    using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] void CheckFailed(const char* file, int line, const std::string& what);

template <typename A, typename B>
std::string FormatOperands(const char* expr, const A& a, const B& b) {
    std::ostringstream os;
    os << expr << " (" << a << " vs " << b << ")";
    return os.str();
}
}  // namespace detail

}  // namespace wavelux

#define WAVELUX_CHECK(cond)                                                     \
    do {                                                                        \
        if (!(cond)) ::wavelux::detail::CheckFailed(__FILE__, __LINE__, #cond); \
    } while (0)

#define WAVELUX_CHECK_OP(a, op, b)                                               \
    do {                                                                         \
        if (!((a)op(b)))                                                         \
            ::wavelux::detail::CheckFailed(                                      \
                __FILE__, __LINE__,                                              \
                ::wavelux::detail::FormatOperands(#a " " #op " " #b, (a), (b))); \
    } while (0)

#define CHECK_EQ_W(a, b) WAVELUX_CHECK_OP(a, ==, b)
#define CHECK_LT_W(a, b) WAVELUX_CHECK_OP(a, <, b)
#define CHECK_LE_W(a, b) WAVELUX_CHECK_OP(a, <=, b)

#ifdef NDEBUG
#define WAVELUX_DCHECK(cond) ((void)0)
#else
#define WAVELUX_DCHECK(cond) WAVELUX_CHECK(cond)
#endif
