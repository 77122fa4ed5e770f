// Tests for lib/io: atomic output files, EXR layers, PNG previews.

#include <stdlib.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/atomic_file.h"
#include "io/exr.h"
#include "io/image.h"
#include "io/png.h"
#include "io/srgb.h"
#include "util/error.h"

namespace fs = std::filesystem;
using namespace wavelux;

namespace {

// A fresh directory under /tmp, removed with its contents at the end of the test.
class TempDir {
  public:
    TempDir() {
        char name[] = "/tmp/wavelux_io_test.XXXXXX";
        REQUIRE(mkdtemp(name) != nullptr);
        path_ = name;
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    std::string File(const std::string& name) const { return (path_ / name).string(); }
    std::vector<std::string> Entries() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(path_)) names.push_back(e.path().filename());
        return names;
    }

  private:
    fs::path path_;
};

std::string ReadText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

bool SameBits(float a, float b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

bool SameBits(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height || a.pixels.size() != b.pixels.size()) {
        return false;
    }
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            if (!SameBits(a.pixels[i][c], b.pixels[i][c])) return false;
        }
    }
    return true;
}

// Builds a minimal uncompressed scanline EXR by hand with HALF channels, so reading half data
// is tested independently of the writer. `channels` must be sorted; each pixel value of channel
// k is halves[(y * width + x) * channels.size() + k].
std::string HalfExr(int width, int height, const std::vector<std::string>& channels,
                    const std::vector<uint16_t>& halves) {
    std::string out;
    auto u8 = [&](uint8_t v) { out.push_back(static_cast<char>(v)); };
    auto i32 = [&](uint32_t v) {
        for (int i = 0; i < 4; ++i) u8(static_cast<uint8_t>(v >> (8 * i)));
    };
    auto f32 = [&](float f) {
        uint32_t v;
        std::memcpy(&v, &f, 4);
        i32(v);
    };
    auto str = [&](const std::string& s) { out.append(s.c_str(), s.size() + 1); };
    auto attr = [&](const std::string& name, const std::string& type, uint32_t size) {
        str(name);
        str(type);
        i32(size);
    };

    i32(20000630);  // magic
    i32(2);         // version 2, single-part scanline file
    uint32_t chlist_size = 1;
    for (const auto& c : channels) chlist_size += static_cast<uint32_t>(c.size()) + 1 + 16;
    attr("channels", "chlist", chlist_size);
    for (const auto& c : channels) {
        str(c);
        i32(1);  // HALF
        i32(0);  // pLinear + reserved
        i32(1);  // xSampling
        i32(1);  // ySampling
    }
    u8(0);
    attr("compression", "compression", 1);
    u8(0);  // NO_COMPRESSION
    for (const char* window : {"dataWindow", "displayWindow"}) {
        attr(window, "box2i", 16);
        i32(0);
        i32(0);
        i32(static_cast<uint32_t>(width - 1));
        i32(static_cast<uint32_t>(height - 1));
    }
    attr("lineOrder", "lineOrder", 1);
    u8(0);  // INCREASING_Y
    attr("pixelAspectRatio", "float", 4);
    f32(1.0f);
    attr("screenWindowCenter", "v2f", 8);
    f32(0.0f);
    f32(0.0f);
    attr("screenWindowWidth", "float", 4);
    f32(1.0f);
    u8(0);  // end of header

    const size_t nc = channels.size();
    const uint32_t line_bytes = static_cast<uint32_t>(width * nc * 2);
    const size_t table_end = out.size() + 8 * static_cast<size_t>(height);
    for (int y = 0; y < height; ++y) {
        const uint64_t offset = table_end + static_cast<uint64_t>(y) * (8 + line_bytes);
        i32(static_cast<uint32_t>(offset));
        i32(static_cast<uint32_t>(offset >> 32));
    }
    for (int y = 0; y < height; ++y) {
        i32(static_cast<uint32_t>(y));
        i32(line_bytes);
        for (size_t k = 0; k < nc; ++k) {  // channel-major within a scanline
            for (int x = 0; x < width; ++x) {
                const uint16_t h = halves[(static_cast<size_t>(y) * width + x) * nc + k];
                u8(static_cast<uint8_t>(h));
                u8(static_cast<uint8_t>(h >> 8));
            }
        }
    }
    return out;
}

}  // namespace

TEST_CASE("Image indexing is row-major with (0,0) top-left", "[io]") {
    Image img(3, 2, Rgb(0.25f));
    REQUIRE(img.pixels.size() == 6);
    CHECK(img.at(2, 1) == Rgb(0.25f));
    img.at(1, 0) = Rgb(1, 2, 3);
    CHECK(img.pixels[1] == Rgb(1, 2, 3));
    img.at(0, 1) = Rgb(4, 5, 6);
    CHECK(img.pixels[3] == Rgb(4, 5, 6));

    ImageLayers layers{img, {{"display", Image(3, 2)}}};
    CHECK(layers.Find("display") == &layers.layers[0].second);
    CHECK(layers.Find("samples") == nullptr);
}

TEST_CASE("AtomicFile that is not committed leaves nothing behind", "[io]") {
    TempDir dir;
    const std::string target = dir.File("out.txt");
    {
        AtomicFile file(target);
        file.Write("partial");
        CHECK(fs::exists(file.temp_path()));
        CHECK(fs::path(file.temp_path()).parent_path() == fs::path(target).parent_path());
        CHECK_FALSE(fs::exists(target));
    }
    CHECK(dir.Entries().empty());
}

TEST_CASE("AtomicFile commit replaces an existing file", "[io]") {
    TempDir dir;
    const std::string target = dir.File("out.txt");
    WriteFileAtomic(target, "old contents");
    CHECK(ReadText(target) == "old contents");
    {
        AtomicFile file(target);
        file.Write("new ");
        file.Write("contents");
        // Readers still see the old file until the commit.
        CHECK(ReadText(target) == "old contents");
        file.Commit();
        CHECK(file.committed());
    }
    CHECK(ReadText(target) == "new contents");
    CHECK(dir.Entries() == std::vector<std::string>{"out.txt"});
    // Permissions follow the umask rather than mkstemp's 0600.
    CHECK((fs::status(target).permissions() & fs::perms::owner_read) != fs::perms::none);
}

TEST_CASE("Writing into a missing directory throws IoError and creates nothing", "[io]") {
    TempDir dir;
    const std::string missing = dir.File("no_such_dir");
    Image img(2, 2, Rgb(0.5f));
    CHECK_THROWS_AS(WriteFileAtomic(missing + "/a.txt", "x"), IoError);
    CHECK_THROWS_AS(AtomicFile(missing + "/b.txt"), IoError);
    CHECK_THROWS_AS(WriteExr(missing + "/c.exr", img), IoError);
    CHECK_THROWS_AS(WritePngPreview(missing + "/d.png", img), IoError);
    CHECK_THROWS_WITH(WriteExr(missing + "/c.exr", img), Catch::Contains(missing + "/c.exr"));
    CHECK_FALSE(fs::exists(missing));
    CHECK(dir.Entries().empty());
}

TEST_CASE("EXR round trip of main image and two layers is bit-exact", "[io]") {
    TempDir dir;
    const std::string path = dir.File("render.exr");
    const int w = 7, h = 5;
    Image main(w, h), display(w, h), samples(w, h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const float g = static_cast<float>(x + w * y) / (w * h - 1);  // gradient 0..1
            main.at(x, y) = Rgb(g, 1e-3f * g, 123.5f * g);
            display.at(x, y) = Rgb(1e-3f, 123.5f, 0.0f);
            samples.at(x, y) = Rgb(static_cast<float>(x), static_cast<float>(y), 1.0f / 3.0f);
        }
    }
    main.at(0, 0) = Rgb(1e-3f, 123.5f, 0.0f);
    main.at(w - 1, h - 1) = Rgb(-0.0f, 3.4e38f, 1e-40f);  // signed zero, huge, denormal

    WriteExr(path, main, {{"display", &display}, {"samples", &samples}});
    CHECK(dir.Entries() == std::vector<std::string>{"render.exr"});

    const Image main2 = ReadExr(path);
    CHECK(main2.width == w);
    CHECK(main2.height == h);
    CHECK(SameBits(main, main2));
    CHECK(main2.at(0, 0) == Rgb(1e-3f, 123.5f, 0.0f));
    CHECK(SameBits(display, ReadExr(path, "display")));
    CHECK(SameBits(samples, ReadExr(path, "samples")));
    CHECK(ReadExr(path, "samples").at(6, 4) == Rgb(6, 4, 1.0f / 3.0f));
    CHECK(ListExrLayers(path) == std::vector<std::string>{"display", "samples"});

    // The ImageLayers overload writes the same content.
    const std::string path2 = dir.File("render2.exr");
    WriteExr(path2, ImageLayers{main, {{"display", display}}});
    CHECK(SameBits(main, ReadExr(path2)));
    CHECK(SameBits(display, ReadExr(path2, "display")));
}

TEST_CASE("EXR overwrite replaces the old file atomically", "[io]") {
    TempDir dir;
    const std::string path = dir.File("a.exr");
    WriteExr(path, Image(2, 2, Rgb(1.0f)));
    WriteExr(path, Image(3, 1, Rgb(2.0f)));
    const Image img = ReadExr(path);
    CHECK(img.width == 3);
    CHECK(img.at(2, 0) == Rgb(2.0f));
    CHECK(dir.Entries() == std::vector<std::string>{"a.exr"});
}

TEST_CASE("Reading a missing EXR layer throws SceneError naming the file", "[io]") {
    TempDir dir;
    const std::string path = dir.File("main_only.exr");
    Image img(2, 2, Rgb(0.5f));
    Image display(2, 2);
    WriteExr(path, img, {{"display", &display}});
    CHECK_THROWS_AS(ReadExr(path, "samples"), SceneError);
    CHECK_THROWS_WITH(ReadExr(path, "samples"), Catch::Contains(path) &&
                                                    Catch::Contains("samples.R") &&
                                                    Catch::Contains("display"));
    CHECK_THROWS_AS(ReadExr(dir.File("does_not_exist.exr")), SceneError);

    const std::string garbage = dir.File("garbage.exr");
    WriteFileAtomic(garbage, "this is not an EXR file");
    CHECK_THROWS_AS(ReadExr(garbage), SceneError);
    CHECK_THROWS_WITH(ReadExr(garbage), Catch::Contains(garbage));
}

TEST_CASE("Invalid EXR layers are rejected before anything is written", "[io]") {
    TempDir dir;
    const std::string path = dir.File("bad.exr");
    Image main(2, 2), wrong_size(3, 2), same(2, 2);
    CHECK_THROWS_AS(WriteExr(path, main, {{"x", &wrong_size}}), IoError);
    CHECK_THROWS_AS(WriteExr(path, main, {{"", &same}}), IoError);
    CHECK_THROWS_AS(WriteExr(path, main, {{"x", &same}, {"x", &same}}), IoError);
    CHECK_THROWS_AS(WriteExr(path, main, {{"x", nullptr}}), IoError);
    CHECK_THROWS_AS(WriteExr(path, Image()), IoError);
    CHECK(dir.Entries().empty());
}

TEST_CASE("EXR reader converts half channels to float", "[io]") {
    TempDir dir;
    // 2x2, channels sorted B, G, R. Halves: 0x3C00 = 1, 0x3800 = 0.5, 0x4000 = 2,
    // 0xBE00 = -1.5, 0x7BFF = 65504, 0x0001 = 2^-24 (smallest denormal).
    const std::vector<uint16_t> halves = {
        0x3C00, 0x3800, 0x0000,  // (0,0): B=1, G=0.5, R=0
        0x4000, 0x3C00, 0xBE00,  // (1,0): B=2, G=1, R=-1.5
        0x7BFF, 0x0001, 0x3800,  // (0,1)
        0x0000, 0x0000, 0x4000,  // (1,1)
    };
    const std::string path = dir.File("half.exr");
    WriteFileAtomic(path, HalfExr(2, 2, {"B", "G", "R"}, halves));
    const Image img = ReadExr(path);
    REQUIRE(img.width == 2);
    REQUIRE(img.height == 2);
    CHECK(img.at(0, 0) == Rgb(0.0f, 0.5f, 1.0f));
    CHECK(img.at(1, 0) == Rgb(-1.5f, 1.0f, 2.0f));
    CHECK(img.at(0, 1) == Rgb(0.5f, std::ldexp(1.0f, -24), 65504.0f));
    CHECK(img.at(1, 1) == Rgb(2.0f, 0.0f, 0.0f));

    // A file lacking B must be rejected with the file name in the message.
    const std::string partial = dir.File("rg_only.exr");
    WriteFileAtomic(partial, HalfExr(1, 1, {"G", "R"}, {0x3C00, 0x3C00}));
    CHECK_THROWS_AS(ReadExr(partial), SceneError);
    CHECK_THROWS_WITH(ReadExr(partial), Catch::Contains(partial) && Catch::Contains("'B'"));
}

TEST_CASE("sRGB encoding of known values", "[io]") {
    CHECK(LinearToSrgb8(0.0f) == 0);
    CHECK(LinearToSrgb8(1.0f) == 255);
    CHECK(LinearToSrgb8(0.5f) == 188);  // 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354 -> 187.5
    // At the breakpoint both branches agree: 12.92 * 0.0031308 = 0.04045 -> 10.3.
    CHECK(SrgbEncode(0.0031308f) == Approx(0.040449936f).epsilon(1e-6));
    CHECK(1.055f * std::pow(0.0031308f, 1.0f / 2.4f) - 0.055f ==
          Approx(0.040449936f).epsilon(1e-4));
    CHECK(LinearToSrgb8(0.0031308f) == 10);
    CHECK(LinearToSrgb8(0.001f) == 3);   // linear segment: 12.92e-3 * 255 = 3.29
    CHECK(LinearToSrgb8(0.18f) == 118);  // 0.4614 * 255 = 117.7
    CHECK(LinearToSrgb8(-1.0f) == 0);    // clamped
    CHECK(LinearToSrgb8(7.0f) == 255);   // clamped
    CHECK(LinearToSrgb8(NAN) == 0);
    CHECK(LinearToSrgb8(INFINITY) == 255);
}

TEST_CASE("PNG preview encodes with exposure and round-trips", "[io]") {
    TempDir dir;
    Image img(4, 2);
    img.at(0, 0) = Rgb(0.0f, 1.0f, 0.5f);
    img.at(1, 0) = Rgb(0.0031308f, 2.0f, -3.0f);
    img.at(2, 0) = Rgb(0.25f, 0.5f, 0.125f);
    img.at(3, 1) = Rgb(1.0f, 0.0f, 0.0f);

    const std::string path = dir.File("preview.png");
    WritePngPreview(path, img);
    int w = 0, h = 0;
    std::vector<uint8_t> rgb = ReadPng8(path, w, h);
    REQUIRE(w == 4);
    REQUIRE(h == 2);
    REQUIRE(rgb.size() == 4 * 2 * 3);
    CHECK(rgb == EncodePreviewRgb8(img));
    auto px = [&](int x, int y, int c) { return static_cast<int>(rgb[(y * w + x) * 3 + c]); };
    CHECK(px(0, 0, 0) == 0);
    CHECK(px(0, 0, 1) == 255);
    CHECK(px(0, 0, 2) == 188);
    CHECK(px(1, 0, 0) == 10);
    CHECK(px(1, 0, 1) == 255);
    CHECK(px(1, 0, 2) == 0);
    CHECK(px(3, 1, 0) == 255);  // bottom-right stays bottom-right
    CHECK(px(0, 1, 0) == 0);

    // +1 stop doubles before encoding: 0.25 -> 0.5 (188), 0.5 -> 1 (255), 0.125 -> 0.25.
    WritePngPreview(path, img, 1.0);
    rgb = ReadPng8(path, w, h);
    CHECK(px(2, 0, 0) == 188);
    CHECK(px(2, 0, 1) == 255);
    CHECK(px(2, 0, 2) == LinearToSrgb8(0.25f));
    CHECK(px(1, 0, 0) == LinearToSrgb8(2 * 0.0031308f));
    // -1 stop halves.
    WritePngPreview(path, img, -1.0);
    rgb = ReadPng8(path, w, h);
    CHECK(px(0, 0, 1) == 188);
    CHECK(dir.Entries() == std::vector<std::string>{"preview.png"});
}

TEST_CASE("WritePng8 round-trips raw bytes and validates input", "[io]") {
    TempDir dir;
    const int w = 5, h = 3;
    std::vector<uint8_t> rgb(w * h * 3);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>(i * 37 + 11);
    const std::string path = dir.File("plot.png");
    WritePng8(path, w, h, rgb);
    int rw = 0, rh = 0;
    CHECK(ReadPng8(path, rw, rh) == rgb);
    CHECK(rw == w);
    CHECK(rh == h);

    CHECK_THROWS_AS(WritePng8(dir.File("short.png"), w, h, std::vector<uint8_t>(10)), IoError);
    CHECK_THROWS_AS(WritePng8(dir.File("empty.png"), 0, 0, {}), IoError);
    CHECK_THROWS_AS(ReadPng8(dir.File("missing.png"), rw, rh), SceneError);
    WriteFileAtomic(dir.File("fake.png"), "not a png");
    CHECK_THROWS_WITH(ReadPng8(dir.File("fake.png"), rw, rh),
                      Catch::Contains(dir.File("fake.png")));

    // A PNG cut short is reported through libpng's error path, not a crash.
    const std::string full = ReadText(path);
    const std::string cut = dir.File("cut.png");
    WriteFileAtomic(cut, full.substr(0, full.size() / 2));
    CHECK_THROWS_AS(ReadPng8(cut, rw, rh), SceneError);
    CHECK_THROWS_WITH(ReadPng8(cut, rw, rh), Catch::Contains(cut));
}
