#pragma once
// Thread-count control for the whole library (TBB). A ThreadLimit in scope caps the number of
// worker threads; 0 means all cores.

#include <memory>

namespace wavelux {

class ThreadLimit {
  public:
    explicit ThreadLimit(int threads);
    ~ThreadLimit();
    ThreadLimit(const ThreadLimit&) = delete;
    ThreadLimit& operator=(const ThreadLimit&) = delete;
    static int HardwareThreads();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace wavelux
