#pragma once
// Cheap always-on named counters ("Category/Name"), printed with --stats and put into
// reports. Declare one at namespace scope and add to it from any thread:
//   static StatCounter g_rays("Visibility/occlusion rays");
//   g_rays += n;

#include <atomic>
#include <cstdint>
#include <map>
#include <string>

namespace wavelux {

class StatCounter {
  public:
    explicit StatCounter(const char* name);
    StatCounter(const StatCounter&) = delete;
    StatCounter& operator=(const StatCounter&) = delete;

    void operator+=(std::int64_t n) { value_.fetch_add(n, std::memory_order_relaxed); }
    void operator++() { value_.fetch_add(1, std::memory_order_relaxed); }
    std::int64_t value() const { return value_.load(std::memory_order_relaxed); }
    const char* name() const { return name_; }
    void Reset() { value_ = 0; }

  private:
    const char* name_;
    std::atomic<std::int64_t> value_{0};
};

namespace stats {
// All counters with their current values, sorted by name (zero counters included).
std::map<std::string, std::int64_t> Snapshot();
void ResetAll();
}  // namespace stats

}  // namespace wavelux
