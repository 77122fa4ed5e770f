#pragma once
// A small, fast, reproducible random number generator (PCG32, O'Neill 2014) and a seed
// hash so every stochastic step can derive an independent stream from (seed, ids...).

#include <cstdint>

namespace wavelux {

// 64-bit mix (SplitMix64 finaliser): turns structured keys into well-spread seeds.
constexpr std::uint64_t MixBits(std::uint64_t v) {
    v ^= v >> 31;
    v *= 0x7fb5d329728ea185ULL;
    v ^= v >> 27;
    v *= 0x81dadef4bc2dd44dULL;
    v ^= v >> 33;
    return v;
}

constexpr std::uint64_t HashSeed(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0) {
    return MixBits(a ^ MixBits(b + 0x9e3779b97f4a7c15ULL) ^ MixBits(c + 0x632be59bd9b4e019ULL));
}

class Rng {
  public:
    explicit Rng(std::uint64_t seed = 0, std::uint64_t stream = 0) { Seed(seed, stream); }

    void Seed(std::uint64_t seed, std::uint64_t stream = 0) {
        state_ = 0;
        inc_ = (MixBits(stream) << 1u) | 1u;
        Next();
        state_ += MixBits(seed);
        Next();
    }

    std::uint32_t Next() {
        const std::uint64_t old = state_;
        state_ = old * 6364136223846793005ULL + inc_;
        const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
        const auto rot = static_cast<std::uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
    }

    // Uniform in [0, 1).
    double Uniform() { return (Next() >> 8) * (1.0 / 16777216.0) + (Next() >> 11) * 0x1p-45; }
    float UniformFloat() { return float(Next() >> 8) * 0x1p-24f; }

  private:
    std::uint64_t state_ = 0;
    std::uint64_t inc_ = 1;
};

}  // namespace wavelux
