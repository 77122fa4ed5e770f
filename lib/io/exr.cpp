#include "io/exr.h"

#include <ImathBox.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfPixelType.h>

#include <climits>
#include <cstddef>
#include <exception>
#include <set>

#include "io/atomic_file.h"
#include "util/error.h"

namespace wavelux {
namespace {

// Slices address the r, g, b members of packed Rgb pixels directly.
static_assert(sizeof(Rgb) == 3 * sizeof(float), "Rgb must be three packed floats");
constexpr size_t kComponentOffset[3] = {offsetof(Rgb, r), offsetof(Rgb, g), offsetof(Rgb, b)};
constexpr const char* kComponentName[3] = {"R", "G", "B"};

std::string ChannelName(const std::string& layer, int component) {
    return layer.empty() ? std::string(kComponentName[component])
                         : layer + "." + kComponentName[component];
}

void CheckWritable(const std::string& path, const Image& image, const std::string& what,
                   const Image& main) {
    if (image.width <= 0 || image.height <= 0) throw IoError(path, what + " is empty");
    if (image.pixels.size() != static_cast<size_t>(image.width) * image.height) {
        throw IoError(path, what + " has a pixel count that does not match its size");
    }
    if (image.width != main.width || image.height != main.height) {
        throw IoError(path, what + " differs in size from the main image");
    }
}

// Declares the three float channels of one layer and points them at `image`.
void AddLayer(const std::string& layer, const Image& image, Imf::Header& header,
              Imf::FrameBuffer& frame) {
    // OpenEXR only reads through the pointer when writing, so dropping const is safe.
    char* base = const_cast<char*>(reinterpret_cast<const char*>(image.pixels.data()));
    const size_t x_stride = sizeof(Rgb);
    const size_t y_stride = x_stride * static_cast<size_t>(image.width);
    for (int c = 0; c < 3; ++c) {
        const std::string name = ChannelName(layer, c);
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        frame.insert(name, Imf::Slice(Imf::FLOAT, base + kComponentOffset[c], x_stride, y_stride));
    }
}

std::string DescribeLayers(const Imf::ChannelList& channels) {
    std::set<std::string> names;
    channels.layers(names);
    std::string s = channels.findChannel("R") ? "<main>" : "";
    for (const std::string& name : names) s += (s.empty() ? "" : ", ") + name;
    return s.empty() ? "none" : s;
}

}  // namespace

void WriteExr(const std::string& path, const Image& main,
              const std::vector<std::pair<std::string, const Image*>>& layers) {
    CheckWritable(path, main, "main image", main);
    std::set<std::string> seen;
    for (const auto& [name, image] : layers) {
        if (name.empty()) throw IoError(path, "EXR layer with an empty name");
        if (!seen.insert(name).second) throw IoError(path, "duplicate EXR layer '" + name + "'");
        if (image == nullptr) throw IoError(path, "EXR layer '" + name + "' has no image");
        CheckWritable(path, *image, "layer '" + name + "'", main);
    }

    AtomicFile file(path);
    try {
        Imf::Header header(main.width, main.height);
        header.compression() = Imf::ZIP_COMPRESSION;
        Imf::FrameBuffer frame;
        AddLayer("", main, header, frame);
        for (const auto& [name, image] : layers) AddLayer(name, *image, header, frame);
        {
            // The destructor writes the scanline offset table, so it must run before Commit().
            Imf::OutputFile out(file.temp_path().c_str(), header);
            out.setFrameBuffer(frame);
            out.writePixels(main.height);
        }
        // ~OutputFile swallows errors (e.g. a full disk while writing the offset table); reopen
        // the file to make sure it is complete before it replaces the target.
        Imf::InputFile check(file.temp_path().c_str());
        if (!check.isComplete()) throw IoError(path, "EXR output is incomplete");
    } catch (const IoError&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(path, std::string("cannot write EXR: ") + e.what());
    }
    file.Commit();
}

void WriteExr(const std::string& path, const ImageLayers& images) {
    std::vector<std::pair<std::string, const Image*>> layers;
    layers.reserve(images.layers.size());
    for (const auto& [name, image] : images.layers) layers.emplace_back(name, &image);
    WriteExr(path, images.main, layers);
}

Image ReadExr(const std::string& path, const std::string& layer) {
    try {
        Imf::InputFile in(path.c_str());
        const Imf::Header& header = in.header();
        const Imf::ChannelList& channels = header.channels();
        for (int c = 0; c < 3; ++c) {
            const std::string name = ChannelName(layer, c);
            const Imf::Channel* channel = channels.findChannel(name);
            if (channel == nullptr) {
                throw SceneError({path, 0, {}},
                                 "missing EXR channel '" + name +
                                     "' (layers present: " + DescribeLayers(channels) + ")");
            }
            if (channel->xSampling != 1 || channel->ySampling != 1) {
                throw SceneError({path, 0, {}},
                                 "subsampled EXR channel '" + name + "' is not supported");
            }
        }

        const Imath::Box2i window = header.dataWindow();
        const long long width = static_cast<long long>(window.max.x) - window.min.x + 1;
        const long long height = static_cast<long long>(window.max.y) - window.min.y + 1;
        if (width <= 0 || height <= 0 || width > INT_MAX || height > INT_MAX ||
            width * height > (1LL << 31)) {
            throw SceneError({path, 0, {}}, "unsupported EXR data window size");
        }
        Image image(static_cast<int>(width), static_cast<int>(height));

        Imf::FrameBuffer frame;
        const char* base = reinterpret_cast<const char*>(image.pixels.data());
        for (int c = 0; c < 3; ++c) {
            // Make() offsets the base pointer so that the data window origin maps to (0, 0).
            frame.insert(ChannelName(layer, c),
                         Imf::Slice::Make(Imf::FLOAT, base + kComponentOffset[c], window,
                                          sizeof(Rgb), sizeof(Rgb) * image.width));
        }
        in.setFrameBuffer(frame);
        in.readPixels(window.min.y, window.max.y);
        return image;
    } catch (const SceneError&) {
        throw;
    } catch (const std::exception& e) {
        throw SceneError({path, 0, {}}, std::string("cannot read EXR: ") + e.what());
    }
}

std::vector<std::string> ListExrLayers(const std::string& path) {
    try {
        Imf::InputFile in(path.c_str());
        std::set<std::string> names;
        in.header().channels().layers(names);
        return {names.begin(), names.end()};
    } catch (const std::exception& e) {
        throw SceneError({path, 0, {}}, std::string("cannot read EXR: ") + e.what());
    }
}

}  // namespace wavelux
