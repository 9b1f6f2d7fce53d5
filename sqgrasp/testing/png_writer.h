#pragma once

// Test support, not installed: writes PNG fixtures with libpng (gtest
// assertions report failures).

#include <gtest/gtest.h>
#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <string>
#include <vector>

namespace sqgrasp::test {

// Writes a PNG with libpng; false on a libpng error. `samples` holds one value
// a channel, row-major, written big-endian when bit_depth is 16.
inline bool WritePngRows(std::FILE* file, png_uint_32 width, png_uint_32 height, int bit_depth,
                         int colour_type, int interlace, png_bytepp rows) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) return false;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, width, height, bit_depth, colour_type, interlace,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

inline void WritePng(const std::string& path, int width, int height,
                     const std::vector<int>& samples, int bit_depth = 16,
                     int colour_type = PNG_COLOR_TYPE_GRAY, int interlace = PNG_INTERLACE_NONE) {
  const int channels = colour_type == PNG_COLOR_TYPE_RGB ? 3 : 1;
  const int bytes_per_sample = bit_depth == 16 ? 2 : 1;
  const std::size_t row_bytes = std::size_t{1} * width * channels * bytes_per_sample;
  ASSERT_EQ(samples.size(), std::size_t{1} * width * height * channels);
  std::vector<png_byte> pixels(row_bytes * height);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (bytes_per_sample == 2) {
      pixels[2 * i] = static_cast<png_byte>(samples[i] >> 8);
      pixels[2 * i + 1] = static_cast<png_byte>(samples[i] & 0xFF);
    } else {
      pixels[i] = static_cast<png_byte>(samples[i]);
    }
  }
  std::vector<png_bytep> rows(height);
  for (int v = 0; v < height; ++v) rows[v] = pixels.data() + v * row_bytes;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  ASSERT_NE(file, nullptr);
  const bool written =
      WritePngRows(file, width, height, bit_depth, colour_type, interlace, rows.data());
  std::fclose(file);
  ASSERT_TRUE(written) << path;
}

}  // namespace sqgrasp::test
