#include "util/interrupter.h"

#include <algorithm>

#include "util/error.h"

namespace wavelux {

ProgressTask::ProgressTask(Interrupter* interrupter, std::string_view phase, std::uint64_t total)
    : interrupter_(interrupter), total_(std::max<std::uint64_t>(total, 1)) {
    if (interrupter_) interrupter_->Begin(phase);
}

ProgressTask::~ProgressTask() {
    if (interrupter_) {
        interrupter_->Progress(1.0);
        interrupter_->End();
    }
}

void ProgressTask::SetTotal(std::uint64_t total) {
    total_ = std::max<std::uint64_t>(total, 1);
}

void ProgressTask::Advance(std::uint64_t n) {
    const std::uint64_t done = done_.fetch_add(n, std::memory_order_relaxed) + n;
    if (!interrupter_) return;
    // Report about every 0.5% of the work so the interrupter is not called per item.
    const std::uint64_t total = total_.load(std::memory_order_relaxed);
    const std::uint64_t step = std::max<std::uint64_t>(total / 200, 1);
    std::uint64_t next = next_report_.load(std::memory_order_relaxed);
    if (done >= next &&
        next_report_.compare_exchange_strong(next, done + step, std::memory_order_relaxed)) {
        const double fraction = std::min(1.0, double(done) / double(total));
        if (!interrupter_->Progress(fraction)) cancelled_ = true;
    }
    if (cancelled_.load(std::memory_order_relaxed)) throw Cancelled();
}

void ProgressTask::ThrowIfCancelled() const {
    if (cancelled_.load(std::memory_order_relaxed)) throw Cancelled();
    if (interrupter_ &&
        !interrupter_->Progress(std::min(1.0, double(done_.load()) / double(total_.load())))) {
        throw Cancelled();
    }
}

}  // namespace wavelux
