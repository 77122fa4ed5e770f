#include "util/parallel.h"

#include <tbb/global_control.h>

#include <thread>

namespace wavelux {

struct ThreadLimit::Impl {
    explicit Impl(int n) : control(tbb::global_control::max_allowed_parallelism, size_t(n)) {}
    tbb::global_control control;
};

ThreadLimit::ThreadLimit(int threads) {
    if (threads > 0) impl_ = std::make_unique<Impl>(threads);
}
ThreadLimit::~ThreadLimit() = default;

int ThreadLimit::HardwareThreads() {
    const unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1 : int(n);
}

}  // namespace wavelux
