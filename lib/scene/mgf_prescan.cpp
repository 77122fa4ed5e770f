#include "scene/mgf_prescan.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "scene/mgf_lexer.h"

namespace wavelux::mgf {

namespace fs = std::filesystem;

std::size_t EstimateSurfaces(const fs::path& path, int segments, int depth) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return 0;
    const auto n = std::size_t(segments), half = std::size_t(std::max(3, segments / 2));
    auto primitive = [&](std::string_view e) -> std::size_t {
        if (e == "sph" || e == "torus") return n * half;
        if (e == "cyl" || e == "cone" || e == "ring") return n;
        if (e == "prism") return 6;
        return 0;
    };
    std::vector<char> buf(std::size_t(1) << 16);
    enum { kStart, kToken, kRest } state = kStart;
    enum { kOther, kFace, kInclude } kind = kOther;
    char token[8];
    std::size_t len = 0, total = 0, got = 0, words = 0;
    bool in_word = false;
    std::string include;  // the rest of an "i" line
    auto end_line = [&]() {
        if (state == kToken) total += primitive({token, len});
        if (kind == kFace) total += words <= 4 ? 1 : words - 2;
        if (kind == kInclude && depth > 0) {
            std::vector<std::string_view> t;
            Split(include, t);
            double instances = 1;
            for (std::size_t k = 1; k + 1 < t.size(); ++k)
                if (t[k] == "-a" || t[k] == "-i")
                    instances *= std::max(1.0, std::strtod(std::string(t[k + 1]).c_str(), nullptr));
            const fs::path inc(t.empty() ? std::string_view() : t[0]);
            if (!t.empty() && inc.is_relative() && instances <= 1e6)
                total += std::size_t(instances) *
                         EstimateSurfaces(path.parent_path() / inc, segments, depth - 1);
        }
        state = kStart;
        kind = kOther;
    };
    while ((got = std::fread(buf.data(), 1, buf.size(), f)) > 0) {
        for (std::size_t i = 0; i < got; ++i) {
            if (state == kRest && kind == kOther) {  // nothing more to see on this line
                const void* nl = std::memchr(buf.data() + i, '\n', got - i);
                if (!nl) break;
                i = std::size_t(static_cast<const char*>(nl) - buf.data());
            }
            const char c = buf[i];
            if (c == '\n') {
                end_line();
                continue;
            }
            const bool space = c == ' ' || c == '\t' || c == '\r';
            if (state == kStart) {
                if (space) continue;
                state = kToken;
                len = 0;
            }
            if (state == kToken) {
                if (!space) {
                    if (len < sizeof token)
                        token[len++] = c;
                    else
                        state = kRest;  // longer than any entity counted here
                    continue;
                }
                kind = len == 1 && token[0] == 'f'   ? kFace
                       : len == 1 && token[0] == 'i' ? kInclude
                                                     : kOther;
                if (kind == kOther) total += primitive({token, len});
                state = kRest;
                words = 0;
                in_word = false;
                include.clear();
            }
            if (kind == kFace) {  // count the vertex names
                if (!space && !in_word) ++words;
                in_word = !space;
            } else if (kind == kInclude) {
                include += c;
            }
        }
    }
    end_line();
    std::fclose(f);
    return total;
}

}  // namespace wavelux::mgf
