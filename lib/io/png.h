#pragma once
// 8-bit RGB PNG output (previews, plots, heatmaps) and input (tests, comparisons).

#include <cstdint>
#include <string>
#include <vector>

#include "io/image.h"

namespace wavelux {

// Display encoding of a linear picture: scale by 2^exposure_stops, clamp to [0, 1], apply the
// sRGB curve, quantise. Returns width * height * 3 bytes, rows top to bottom.
std::vector<uint8_t> EncodePreviewRgb8(const Image& image, double exposure_stops = 0.0);

// Writes EncodePreviewRgb8(image, exposure_stops) as a PNG, atomically. Throws IoError.
void WritePngPreview(const std::string& path, const Image& image, double exposure_stops = 0.0);

// Writes already-encoded 8-bit RGB bytes (width * height * 3, top row first) as a PNG,
// atomically. Throws IoError.
void WritePng8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);

// The PNG file's bytes for already-encoded 8-bit RGB pixels; `name` names it in errors
// (IoError).
std::string EncodePng8(const std::string& name, int width, int height,
                       const std::vector<uint8_t>& rgb);

// Reads any PNG and converts it to 8-bit RGB (palette and grey expanded, 16-bit reduced,
// alpha dropped). Sets width and height. Throws SceneError (an unreadable input) naming the
// file.
std::vector<uint8_t> ReadPng8(const std::string& path, int& width, int& height);

}  // namespace wavelux
