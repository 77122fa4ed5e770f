#include "io/png.h"

#include <png.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <system_error>

#include "io/atomic_file.h"
#include "io/srgb.h"
#include "util/error.h"

namespace wavelux {
namespace {

// libpng reports errors by longjmp. The functions that call setjmp below create no C++ objects
// of their own after it: everything with a destructor lives in a PngSession owned by the
// caller, and the callbacks never let a C++ exception escape into libpng.
struct PngSession {
    char error[256] = "unknown libpng error";

    // Writing: encoded bytes are appended here.
    std::string encoded;

    // Reading: the file contents and the decoded picture.
    std::string_view input;
    size_t input_pos = 0;
    png_uint_32 width = 0, height = 0;
    std::vector<uint8_t> pixels;
    std::vector<png_bytep> rows;

    void SetError(const char* message) { std::snprintf(error, sizeof error, "%s", message); }

    // Sizes the output buffers; false when memory runs out.
    bool Allocate(png_uint_32 w, png_uint_32 h) {
        try {
            const size_t stride = static_cast<size_t>(w) * 3;
            pixels.assign(stride * h, 0);
            rows.resize(h);
            for (png_uint_32 y = 0; y < h; ++y) rows[y] = pixels.data() + stride * y;
            return true;
        } catch (...) {
            return false;
        }
    }

    bool Append(png_bytep data, size_t length) {
        try {
            encoded.append(reinterpret_cast<const char*>(data), length);
            return true;
        } catch (...) {
            return false;
        }
    }
};

void OnError(png_structp png, png_const_charp message) {
    static_cast<PngSession*>(png_get_error_ptr(png))->SetError(message);
    png_longjmp(png, 1);
}

// Library code never prints; libpng's warnings are not actionable for us.
void OnWarning(png_structp, png_const_charp) {}

void OnWrite(png_structp png, png_bytep data, size_t length) {
    if (!static_cast<PngSession*>(png_get_io_ptr(png))->Append(data, length)) {
        png_error(png, "out of memory");
    }
}

void OnFlush(png_structp) {}

void OnRead(png_structp png, png_bytep data, size_t length) {
    auto* session = static_cast<PngSession*>(png_get_io_ptr(png));
    if (session->input.size() - session->input_pos < length) png_error(png, "truncated PNG file");
    std::memcpy(data, session->input.data() + session->input_pos, length);
    session->input_pos += length;
}

// Encodes width x height RGB8 rows into session->encoded. False (with session->error set) on
// failure.
bool EncodePng(PngSession* session, png_uint_32 width, png_uint_32 height, const uint8_t* rgb) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, session, OnError, OnWarning);
    if (png == nullptr) {
        session->SetError("cannot create PNG writer");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (info == nullptr) {
        png_destroy_write_struct(&png, nullptr);
        session->SetError("cannot create PNG writer");
        return false;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    png_set_write_fn(png, session, OnWrite, OnFlush);
    png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_write_info(png, info);
    const size_t stride = static_cast<size_t>(width) * 3;
    for (png_uint_32 y = 0; y < height; ++y) png_write_row(png, rgb + stride * y);
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return true;
}

// Decodes session->input into session->pixels as 8-bit RGB. False (with session->error set)
// on failure.
bool DecodePng(PngSession* session) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, session, OnError, OnWarning);
    if (png == nullptr) {
        session->SetError("cannot create PNG reader");
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (info == nullptr) {
        png_destroy_read_struct(&png, nullptr, nullptr);
        session->SetError("cannot create PNG reader");
        return false;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        return false;
    }
    png_set_read_fn(png, session, OnRead);
    png_read_info(png, info);
    // Normalise every colour type and depth to 8-bit RGB.
    png_set_expand(png);
    png_set_scale_16(png);
    png_set_strip_alpha(png);
    png_set_gray_to_rgb(png);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    session->width = png_get_image_width(png, info);
    session->height = png_get_image_height(png, info);
    if (png_get_channels(png, info) != 3 || png_get_bit_depth(png, info) != 8 ||
        png_get_rowbytes(png, info) != static_cast<size_t>(session->width) * 3) {
        png_error(png, "unsupported PNG pixel layout");
    }
    if (!session->Allocate(session->width, session->height)) png_error(png, "out of memory");
    png_read_image(png, session->rows.data());
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
    return true;
}

std::string ReadWholeFile(const std::string& path) {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                         &std::fclose);
    if (!file)
        throw SceneError({path, 0, {}}, "cannot open: " + std::generic_category().message(errno));
    std::string contents;
    char buffer[65536];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) contents.append(buffer, n);
    if (std::ferror(file.get())) throw SceneError({path, 0, {}}, "read failed");
    return contents;
}

}  // namespace

std::vector<uint8_t> EncodePreviewRgb8(const Image& image, double exposure_stops) {
    const float scale = static_cast<float>(std::exp2(exposure_stops));
    std::vector<uint8_t> rgb;
    rgb.reserve(image.pixels.size() * 3);
    for (const Rgb& p : image.pixels) {
        for (int c = 0; c < 3; ++c) rgb.push_back(LinearToSrgb8(p[c] * scale));
    }
    return rgb;
}

void WritePngPreview(const std::string& path, const Image& image, double exposure_stops) {
    WritePng8(path, image.width, image.height, EncodePreviewRgb8(image, exposure_stops));
}

std::string EncodePng8(const std::string& name, int width, int height,
                       const std::vector<uint8_t>& rgb) {
    if (width <= 0 || height <= 0) throw IoError(name, "cannot write an empty PNG");
    if (rgb.size() != static_cast<size_t>(width) * static_cast<size_t>(height) * 3) {
        throw IoError(name, "PNG pixel data does not match its size");
    }
    PngSession session;
    if (!EncodePng(&session, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
                   rgb.data())) {
        throw IoError(name, std::string("cannot encode PNG: ") + session.error);
    }
    return std::move(session.encoded);
}

void WritePng8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb) {
    WriteFileAtomic(path, EncodePng8(path, width, height, rgb));
}

std::vector<uint8_t> ReadPng8(const std::string& path, int& width, int& height) {
    const std::string contents = ReadWholeFile(path);
    if (contents.size() < 8 ||
        png_sig_cmp(reinterpret_cast<png_const_bytep>(contents.data()), 0, 8) != 0) {
        throw SceneError({path, 0, {}}, "not a PNG file");
    }
    PngSession session;
    session.input = contents;
    if (!DecodePng(&session))
        throw SceneError({path, 0, {}}, std::string("cannot read PNG: ") + session.error);
    width = static_cast<int>(session.width);
    height = static_cast<int>(session.height);
    return std::move(session.pixels);
}

}  // namespace wavelux
