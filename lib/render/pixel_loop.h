#pragma once
// The image loop shared by the direct display, the final gather and the reference path
// tracer: every pixel in parallel over 16 × 16 tiles, each pixel with its own random stream
// (so images do not depend on the thread count), and the stratified positions of its samples.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "geometry/vec.h"
#include "util/interrupter.h"
#include "util/rng.h"

namespace wavelux {

// Sample positions inside a pixel: `count` cells of a gx × gy grid (gx = ⌈√count⌉, gx·gy ≥
// count), drawn without replacement when the grid has more cells, each jittered uniformly.
class PixelStrata {
  public:
    explicit PixelStrata(int count)
        : count_(std::max(1, count)),
          gx_(int(std::ceil(std::sqrt(double(count_))))),
          gy_((count_ + gx_ - 1) / gx_) {}
    int size() const { return count_; }

    // Calls fn(k, offset) for the pixel's samples k = 0 … size() − 1 in order, the offset in
    // [0, 1)² drawn from `rng` just before fn runs (fn may draw from `rng` too).
    template <typename Fn>
    void ForEach(Rng& rng, Fn&& fn) const {
        const int cells = gx_ * gy_;
        thread_local std::vector<int> order;
        if (cells > count_) {
            order.resize(std::size_t(cells));
            for (int c = 0; c < cells; ++c) order[std::size_t(c)] = c;
        }
        for (int k = 0; k < count_; ++k) {
            int cell = k;
            if (cells > count_) {
                // Partial Fisher–Yates: sample k takes a uniformly random unused cell.
                const int pick = k + std::min(cells - k - 1, int(rng.Uniform() * (cells - k)));
                std::swap(order[std::size_t(k)], order[std::size_t(pick)]);
                cell = order[std::size_t(k)];
            }
            const double sx = (cell % gx_ + rng.Uniform()) / gx_;
            const double sy = (cell / gx_ + rng.Uniform()) / gy_;
            fn(k, Vec2{sx, sy});
        }
    }

  private:
    int count_, gx_, gy_;
};

// Calls pixel(x, y, rng) for every pixel of a width × height image, in parallel over 16 × 16
// tiles (progress per tile, under `task`), with rng seeded from (seed, pixel, stream).
// Per-tile state goes in `Tile` (default-constructed per parallel chunk): pixel(x, y, rng,
// tile), and finish(tile) is called once per chunk.
template <typename Tile, typename Pixel, typename Finish>
void ForEachPixel(int width, int height, std::uint64_t seed, std::uint64_t stream,
                  const char* task, Interrupter* interrupter, Pixel&& pixel, Finish&& finish) {
    constexpr int kTile = 16;
    const int tiles_x = (width + kTile - 1) / kTile, tiles_y = (height + kTile - 1) / kTile;
    ProgressTask progress(interrupter, task, std::uint64_t(tiles_x) * std::uint64_t(tiles_y));
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y, 1), [&](const auto& range) {
        Tile tile{};
        for (int t = range.begin(); t != range.end(); ++t) {
            const int x0 = (t % tiles_x) * kTile, y0 = (t / tiles_x) * kTile;
            for (int y = y0; y < std::min(height, y0 + kTile); ++y) {
                for (int x = x0; x < std::min(width, x0 + kTile); ++x) {
                    Rng rng(HashSeed(seed, std::uint64_t(y) * 65536u + std::uint64_t(x), stream));
                    pixel(x, y, rng, tile);
                }
            }
            progress.Advance();
        }
        finish(tile);
    });
}

}  // namespace wavelux
