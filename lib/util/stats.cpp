#include "util/stats.h"

#include <mutex>
#include <vector>

namespace wavelux {
namespace {
struct Registry {
    std::mutex mutex;
    std::vector<StatCounter*> counters;
};
Registry& TheRegistry() {
    static Registry r;
    return r;
}
}  // namespace

StatCounter::StatCounter(const char* name) : name_(name) {
    Registry& r = TheRegistry();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.counters.push_back(this);
}

namespace stats {
std::map<std::string, std::int64_t> Snapshot() {
    Registry& r = TheRegistry();
    std::lock_guard<std::mutex> lock(r.mutex);
    std::map<std::string, std::int64_t> out;
    for (const StatCounter* c : r.counters) out[c->name()] += c->value();
    return out;
}
void ResetAll() {
    Registry& r = TheRegistry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (StatCounter* c : r.counters) c->Reset();
}
}  // namespace stats

}  // namespace wavelux
