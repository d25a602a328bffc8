// Issue 13's memory bound: decoding an image file allocates at most 4x its decoded size, from
// memory or from a path (the file is read a buffer at a time, never held whole), whatever the
// file holds besides its pixels. Every allocation of the process is counted here, libpng's and
// libjpeg's own (C malloc) included: the test binary interposes malloc and its relatives over glibc's (__libc_malloc
// and the like), which the shared libraries' calls resolve to, and keeps the live and peak bytes.

#include <gtest/gtest.h>

#include <malloc.h>
#include <png.h>
#include <turbojpeg.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fieldline/io/image_file.hpp"

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FIELDLINE_TEST_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define FIELDLINE_TEST_SANITIZED 1
#endif

#ifdef FIELDLINE_TEST_SANITIZED
// AddressSanitizer replaces malloc itself, so the sanitizer build has nothing to count.
TEST(DecodeMemory, EveryReaderAllocatesAtMostFourTimesTheDecodedSize) {
  GTEST_SKIP() << "AddressSanitizer replaces malloc; the allocation count needs glibc's";
}
#else

namespace {
std::atomic<long long> live_bytes{0}, peak_bytes{0};

// Counts a new block; returns it.
void* noted(void* p) {
  if (p == nullptr) return p;
  const long long now = live_bytes += static_cast<long long>(malloc_usable_size(p));
  long long peak = peak_bytes.load();
  while (now > peak && !peak_bytes.compare_exchange_weak(peak, now)) {
  }
  return p;
}
void forgotten(void* p) {
  if (p != nullptr) live_bytes -= static_cast<long long>(malloc_usable_size(p));
}
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) noexcept { return noted(__libc_malloc(size)); }
void* calloc(std::size_t count, std::size_t size) noexcept { return noted(__libc_calloc(count, size)); }
void* realloc(void* old, std::size_t size) noexcept {
  const long long before = old ? static_cast<long long>(malloc_usable_size(old)) : 0;
  void* p = __libc_realloc(old, size);
  if (p != nullptr || size == 0) live_bytes -= before;  // moved or freed; on failure the old block stays
  return noted(p);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept { return noted(__libc_memalign(alignment, size)); }
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept { return memalign(alignment, size); }
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  void* p = noted(__libc_memalign(alignment, size));
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) noexcept {
  forgotten(p);
  __libc_free(p);
}
}  // extern "C"

namespace fieldline::io {
namespace {

constexpr double kMaxAllocationPerDecodedByte = 4.0;  // issue 13's bound

// A gradient with six bits of noise (fixed seed): PNG compresses it about as little as a noisy
// camera frame, so a file read from a path is close to its decoded size, the case where holding
// the file costs most.
Image pattern(int width, int height, PixelFormat format) {
  Image image(width, height, format);
  std::uint32_t state = 12345;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width * bytes_per_pixel(format); ++x) {
      state = state * 1664525u + 1013904223u;
      image.row(y)[x] = static_cast<std::uint8_t>(x * 7 + y * 13 + static_cast<int>((state >> 24) & 0x3F));
    }
  return image;
}

// The most bytes live at once while `read` runs, above those live before it.
template <typename Read>
long long peak_allocation(Read read) {
  const long long before = live_bytes.load();
  peak_bytes = before;
  read();
  return peak_bytes.load() - before;
}

std::string write_file(const std::string& name, const std::vector<std::uint8_t>& bytes) {
  const std::string path = (std::filesystem::temp_directory_path() / ("fieldline_decode_memory_" + name)).string();
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return path;
}

std::vector<std::uint8_t> ascii_pnm(const Image& image) {
  // Every sample as "255 ": the longest an 8-bit ASCII PNM can be, four bytes per sample.
  const int channels = image.format() == PixelFormat::grey8 ? 1 : 3;
  std::string text = std::string(channels == 1 ? "P2" : "P3") + "\n" + std::to_string(image.width()) + " " +
                     std::to_string(image.height()) + "\n255\n";
  for (int y = 0; y < image.height(); ++y)
    for (int i = 0; i < image.width() * channels; ++i) text += "255 ";
  return {text.begin(), text.end()};
}

std::vector<std::uint8_t> turbojpeg(const Image& image, int subsampling, int quality, int flags) {
  tjhandle handle = tjInitCompress();
  unsigned char* out = nullptr;
  unsigned long size = 0;
  const bool grey = image.format() == PixelFormat::grey8;
  const int status = tjCompress2(handle, image.data(), image.width(), static_cast<int>(image.stride()), image.height(),
                                 grey ? TJPF_GRAY : TJPF_RGB, &out, &size, subsampling, quality, flags);
  std::vector<std::uint8_t> bytes;
  if (status == 0) bytes.assign(out, out + size);
  tjFree(out);
  tjDestroy(handle);
  return bytes;
}

// Every sample random: the largest a JPEG gets at quality 100 (about 1 byte per sample).
Image noise(int width, int height, PixelFormat format) {
  Image image(width, height, format);
  std::uint32_t state = 777;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width * bytes_per_pixel(format); ++x)
      image.row(y)[x] = static_cast<std::uint8_t>((state = state * 1664525u + 1013904223u) >> 24);
  return image;
}

void put_be32(std::vector<std::uint8_t>& bytes, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<std::uint8_t>(value >> (24 - 8 * i)));
}

// `png` with a tEXt chunk of `text_bytes` after its IHDR (the CRC is not checked for a chunk that
// is skipped, and libpng would check it only after reading the chunk).
std::vector<std::uint8_t> with_text_chunk(const std::vector<std::uint8_t>& png, std::uint32_t text_bytes) {
  std::vector<std::uint8_t> bytes(png.begin(), png.begin() + 33);  // signature and IHDR
  put_be32(bytes, text_bytes);
  for (const char c : {'t', 'E', 'X', 't', 'k', '\0'}) bytes.push_back(static_cast<std::uint8_t>(c));
  bytes.resize(bytes.size() + text_bytes - 2, 'a');
  put_be32(bytes, 0);  // CRC
  bytes.insert(bytes.end(), png.begin() + 33, png.end());
  return bytes;
}

// `jpeg` with APP1 segments (Exif's marker) of `total` bytes after its SOI marker.
std::vector<std::uint8_t> with_app_segments(const std::vector<std::uint8_t>& jpeg, std::size_t total) {
  std::vector<std::uint8_t> bytes(jpeg.begin(), jpeg.begin() + 2);
  for (std::size_t done = 0; done < total; done += 65537) {
    bytes.insert(bytes.end(), {0xFF, 0xE1, 0xFF, 0xFF});
    bytes.resize(bytes.size() + 65533, 'x');
  }
  bytes.insert(bytes.end(), jpeg.begin() + 2, jpeg.end());
  return bytes;
}

TEST(DecodeMemory, EveryReaderAllocatesAtMostFourTimesTheDecodedSize) {
  const Image grey = pattern(1024, 768, PixelFormat::grey8);
  const Image colour = pattern(1024, 768, PixelFormat::rgb8);
  struct Case {
    const char* name;
    std::vector<std::uint8_t> bytes;
    std::size_t decoded;
  };
  const std::size_t grey_bytes = 1024u * 768u, colour_bytes = 3u * grey_bytes;
  const std::vector<Case> cases = {
      {"grey.png", encode_png(grey.view()), grey_bytes},
      {"colour.png", encode_png(colour.view()), colour_bytes},
      {"colour.jpg", encode_jpeg(colour.view(), 90), colour_bytes},
      {"progressive.jpg", turbojpeg(colour, TJSAMP_420, 90, TJFLAG_PROGRESSIVE), colour_bytes},
      // Progressive 4:4:4 at quality 100 of noise: libjpeg keeps every coefficient (2 bytes per
      // sample) and the file is about 1 byte per sample, so holding the file would pass 4x.
      {"noise_progressive.jpg", turbojpeg(noise(1024, 768, PixelFormat::grey8), TJSAMP_GRAY, 100, TJFLAG_PROGRESSIVE),
       grey_bytes},
      {"noise_progressive_colour.jpg",
       turbojpeg(noise(1024, 768, PixelFormat::rgb8), TJSAMP_444, 100, TJFLAG_PROGRESSIVE), colour_bytes},
      // Metadata many times the pixels: skipped (PNG) or passed over (JPEG), never held.
      {"text.png", with_text_chunk(encode_png(grey.view()), 20u << 20), grey_bytes},
      {"exif.jpg", with_app_segments(encode_jpeg(grey.view(), 90), 20u << 20), grey_bytes},
      {"grey.pgm", encode_pnm(grey.view()), grey_bytes},
      {"colour.ppm", encode_pnm(colour.view()), colour_bytes},
      {"grey_ascii.pgm", ascii_pnm(grey), grey_bytes},
      {"colour_ascii.ppm", ascii_pnm(colour), colour_bytes},
  };
  // The counter sees allocations at all (a malloc that bypassed it would make every bound pass).
  EXPECT_GE(peak_allocation([] {
              std::vector<std::uint8_t> buffer(1 << 20);
              asm volatile("" : : "r"(buffer.data()) : "memory");
            }),
            1 << 20);
  for (const Case& c : cases) {
    ASSERT_FALSE(c.bytes.empty()) << c.name;
    const std::string path = write_file(c.name, c.bytes);
    // From memory (the file's bytes are the caller's) and from the file (its bytes are read first).
    int width = 0;
    const long long from_memory =
        peak_allocation([&] { width = decode_image(c.bytes.data(), c.bytes.size()).width(); });
    const long long from_file = peak_allocation([&] { width += read_image(path).width(); });
    std::filesystem::remove(path);
    EXPECT_EQ(width, 2048) << c.name;
    const double memory_ratio = static_cast<double>(from_memory) / static_cast<double>(c.decoded);
    const double file_ratio = static_cast<double>(from_file) / static_cast<double>(c.decoded);
    std::printf("%-18s file %8zu B: decode_image %.2f x, read_image %.2f x the decoded size\n", c.name, c.bytes.size(),
                memory_ratio, file_ratio);
    EXPECT_GE(memory_ratio, 1.0) << c.name;  // the image itself is counted
    EXPECT_LE(memory_ratio, kMaxAllocationPerDecodedByte) << c.name;
    EXPECT_LE(file_ratio, kMaxAllocationPerDecodedByte) << c.name;
    // Never held: from a path, the decode as from memory plus the 64 KiB file buffer (and the
    // FILE streams' own small state).
    EXPECT_LE(from_file, from_memory + (64 << 10) + (16 << 10)) << c.name;
  }
}

// Why the PNG reader skips metadata chunks: libpng's simplified reader, given the whole file,
// holds a text chunk whole. This measures libpng alone (no fieldline code), so that the figure
// in docs/RELIABILITY.md has a command.
TEST(DecodeMemory, LibpngAloneHoldsATextChunkWhole) {
  const std::vector<std::uint8_t> png =
      with_text_chunk(encode_png(pattern(64, 64, PixelFormat::grey8).view()), 20u << 20);
  const long long libpng = peak_allocation([&] {
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    if (png_image_begin_read_from_memory(&image, png.data(), png.size())) png_image_free(&image);
  });
  const long long fieldline = peak_allocation([&] { decode_image(png.data(), png.size()); });
  std::printf(
      "64x64 PNG with a 20 MiB tEXt chunk: libpng's header read alone %lld B, fieldline's whole decode %lld B\n",
      libpng, fieldline);
  EXPECT_GE(libpng, 20LL << 20);
  EXPECT_LT(fieldline, 1LL << 20);
}

// Small and thin images: what a decoder allocates whatever the size (libpng's and zlib's state
// and 32 KiB window, libjpeg's tables, the file buffer) and what is padded to whole blocks is not
// proportional to the pixels. A JPEG is coded in units of up to 32x32 pixels (sampling factors up
// to 4; 16x16 for 4:2:0, 32x8 for 4:1:1), and libjpeg's coefficients (progressive) and row buffers
// cover whole units, so a 1-pixel-high image costs as much as one a unit high. The bound is 4x the
// size decoded with width and height rounded up to whole 32s, plus kFixedBytes.
TEST(DecodeMemory, SmallAndThinImagesAllocateAtMostAFixedAmountMore) {
  constexpr long long kFixedBytes = 64 << 10;
  struct Case {
    const char* name;
    std::vector<std::uint8_t> bytes;
    int width, height, channels;
  };
  const auto rgb = [](int width, int height) { return noise(width, height, PixelFormat::rgb8); };
  const auto grey = [](int width, int height) { return noise(width, height, PixelFormat::grey8); };
  const std::vector<Case> cases = {
      {"one.png", encode_png(grey(1, 1).view()), 1, 1, 1},
      {"one.jpg", turbojpeg(rgb(1, 1), TJSAMP_420, 90, TJFLAG_PROGRESSIVE), 1, 1, 3},
      {"one.pgm", encode_pnm(grey(1, 1).view()), 1, 1, 1},
      {"row.png", encode_png(rgb(16384, 1).view()), 16384, 1, 3},
      {"row.jpg", turbojpeg(rgb(16384, 1), TJSAMP_420, 100, TJFLAG_PROGRESSIVE), 16384, 1, 3},
      {"column.jpg", turbojpeg(rgb(1, 16384), TJSAMP_420, 100, TJFLAG_PROGRESSIVE), 1, 16384, 3},
      {"grey_row.jpg", turbojpeg(grey(16384, 1), TJSAMP_GRAY, 100, TJFLAG_PROGRESSIVE), 16384, 1, 1},
      {"grey_row.png", encode_png(grey(16384, 1).view()), 16384, 1, 1},
      {"row_411.jpg", turbojpeg(rgb(16384, 1), TJSAMP_411, 100, TJFLAG_PROGRESSIVE), 16384, 1, 3},
      {"column_440.jpg", turbojpeg(rgb(1, 16384), TJSAMP_440, 100, TJFLAG_PROGRESSIVE), 1, 16384, 3},
  };
  for (const Case& c : cases) {
    ASSERT_FALSE(c.bytes.empty()) << c.name;
    const std::string path = write_file(c.name, c.bytes);
    const long long from_memory = peak_allocation([&] { decode_image(c.bytes.data(), c.bytes.size()); });
    const long long from_file = peak_allocation([&] { read_image(path); });
    std::filesystem::remove(path);
    const auto whole_32s = [](int side) { return (side + 31LL) / 32 * 32; };
    const long long padded = whole_32s(c.width) * whole_32s(c.height) * c.channels;
    std::printf("%-14s padded %7lld B: decode_image %7lld B, read_image %7lld B, bound %7lld B\n", c.name, padded,
                from_memory, from_file, 4 * padded + kFixedBytes);
    EXPECT_LE(from_memory, 4 * padded + kFixedBytes) << c.name;
    EXPECT_LE(from_file, 4 * padded + kFixedBytes) << c.name;
  }
}

}  // namespace
}  // namespace fieldline::io

#endif  // FIELDLINE_TEST_SANITIZED
