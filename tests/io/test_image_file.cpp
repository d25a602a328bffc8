#include <gtest/gtest.h>

// clang-format off
#include <cstddef>
#include <cstdio>
#include <jpeglib.h>  // a test file of many progressive scans, written with a scan script
// clang-format on
#include <png.h>
#include <turbojpeg.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <string>

#include "fieldline/io/image_file.hpp"
#include "support/synthetic.hpp"

// The largest single allocation made while `tracking` is on (hardening tests: readers must check
// that the data can hold what the header claims before allocating for it).
namespace {
std::atomic<bool> tracking{false};
std::atomic<std::size_t> largest_allocation{0};
}  // namespace

void* operator new(std::size_t size) {
  if (tracking.load(std::memory_order_relaxed) && size > largest_allocation.load(std::memory_order_relaxed)) {
    largest_allocation.store(size, std::memory_order_relaxed);
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// The replaced new and delete pair malloc with free; GCC sees both inlined and warns otherwise.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace fieldline::io {
namespace {

std::vector<std::uint8_t> bytes_of(const std::string& text) { return {text.begin(), text.end()}; }

Image decode(const std::vector<std::uint8_t>& bytes) { return decode_image(bytes.data(), bytes.size()); }

std::string decode_error(const std::vector<std::uint8_t>& bytes) {
  try {
    decode(bytes);
  } catch (const ImageFileError& error) {
    return error.what();
  }
  return "(no error)";
}

Image gradient(int width, int height, PixelFormat format) {
  Image image(width, height, format);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width * bytes_per_pixel(format); ++x)
      image.row(y)[x] = static_cast<std::uint8_t>(x * 7 + y * 13);
  return image;
}

bool same_pixels(const Image& a, const Image& b) {
  return a.width() == b.width() && a.height() == b.height() && a.format() == b.format() &&
         std::equal(a.data(), a.data() + a.stride() * a.height(), b.data());
}

TEST(Sniff, ByFirstBytesNotByName) {
  EXPECT_EQ(sniff_format(bytes_of("P5\n1 1\n255\nx").data(), 12), FileFormat::pnm);
  EXPECT_EQ(sniff_format(bytes_of("P7\n").data(), 3), FileFormat::unknown);
  EXPECT_EQ(sniff_format(bytes_of("Px").data(), 2), FileFormat::unknown);
  const auto png = encode_png(gradient(3, 2, PixelFormat::grey8).view());
  EXPECT_EQ(sniff_format(png.data(), png.size()), FileFormat::png);
  const auto jpeg = encode_jpeg(gradient(8, 8, PixelFormat::rgb8).view());
  EXPECT_EQ(sniff_format(jpeg.data(), jpeg.size()), FileFormat::jpeg);
}

TEST(Pnm, BinaryAndAsciiGreyAndColour) {
  // P5 with a comment in the header.
  std::vector<std::uint8_t> p5 = bytes_of("P5\n# made by hand\n3 2\n255\n");
  for (int v : {0, 10, 20, 30, 40, 255}) p5.push_back(static_cast<std::uint8_t>(v));
  const Image grey = decode(p5);
  ASSERT_EQ(grey.format(), PixelFormat::grey8);
  ASSERT_EQ(grey.width(), 3);
  ASSERT_EQ(grey.height(), 2);
  EXPECT_EQ(grey.row(1)[2], 255);
  EXPECT_EQ(grey.row(1)[0], 30);

  const Image ascii = decode(bytes_of("P2 3 2 255  0 10 20\n30 40 255\n"));
  EXPECT_TRUE(same_pixels(ascii, grey));

  const Image colour = decode(bytes_of("P3\n1 1\n15\n15 0 5\n"));
  ASSERT_EQ(colour.format(), PixelFormat::rgb8);
  // 15 -> 255, 0 -> 0, 5 -> (5 * 255 + 7) / 15 = 85
  EXPECT_EQ(colour.data()[0], 255);
  EXPECT_EQ(colour.data()[1], 0);
  EXPECT_EQ(colour.data()[2], 85);

  const Image image = gradient(5, 4, PixelFormat::rgb8);
  EXPECT_TRUE(same_pixels(decode(encode_pnm(image.view())), image));
}

TEST(Pnm, SixteenBitSamplesScaleTo8Bit) {
  std::vector<std::uint8_t> p5 = bytes_of("P5 3 1 65535\n");
  for (int b : {0x00, 0x00, 0x80, 0x00, 0xFF, 0xFF}) p5.push_back(static_cast<std::uint8_t>(b));
  const Image image = decode(p5);
  EXPECT_EQ(image.data()[0], 0);
  // 32768 * 255 / 65535 = 127.50 -> (32768 * 255 + 32767) / 65535 = 128
  EXPECT_EQ(image.data()[1], 128);
  EXPECT_EQ(image.data()[2], 255);
  // maxval 1000, ASCII: 500 -> (500 * 255 + 500) / 1000 = 128
  EXPECT_EQ(decode(bytes_of("P2 1 1 1000 500")).data()[0], 128);
}

TEST(Pnm, BadHeadersAndTruncation) {
  EXPECT_NE(decode_error(bytes_of("P5 2 2 0\n    ")).find("maxval 0"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 2 2 70000\n    ")).find("maxval"), std::string::npos);
  // The header says 4x4 but only 3 bytes follow.
  EXPECT_NE(decode_error(bytes_of("P5 4 4 255\nabc")).find("truncated"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 0 4 255\n")).find("zero width or height"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 4 0 255\n")).find("zero width or height"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 20000 2 255\n")).find("exceeds the cap"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 16000 16000 255\n")).find("exceeds the cap"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 4")).find("truncated PNM header"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 x 4 255\n")).find("not a number"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P2 2 1 255 7")).find("pixel sample"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P2 1 1 9 10")).find("exceeds maxval"), std::string::npos);
  EXPECT_NE(decode_error(bytes_of("P5 1 1 255\n")).find("truncated"), std::string::npos);
}

TEST(Png, RoundTripGreyAndColour) {
  for (PixelFormat format : {PixelFormat::grey8, PixelFormat::rgb8}) {
    const Image image = gradient(17, 9, format);
    EXPECT_TRUE(same_pixels(decode(encode_png(image.view())), image));
  }
  // bgr8 is stored as RGB.
  const std::uint8_t bgr[3] = {1, 2, 3};
  const Image decoded = decode(encode_png(ImageView{bgr, 1, 1, 3, PixelFormat::bgr8}));
  EXPECT_EQ(decoded.data()[0], 3);
  EXPECT_EQ(decoded.data()[2], 1);
}

TEST(Png, EncodingIntoABufferGivesTheSameFileAndReusesTheBuffer) {
  const Image large = gradient(64, 48, PixelFormat::rgb8), small = gradient(17, 9, PixelFormat::grey8);
  std::vector<std::uint8_t> bytes;
  encode_png(large.view(), bytes);
  EXPECT_EQ(bytes, encode_png(large.view()));
  const std::uint8_t* buffer = bytes.data();
  encode_png(small.view(), bytes);  // a smaller file fits in the buffer already there
  EXPECT_EQ(bytes.data(), buffer);
  EXPECT_EQ(bytes, encode_png(small.view()));
  EXPECT_TRUE(same_pixels(decode(bytes), small));
}

TEST(Png, FourByteAndUyvyFormatsAreStoredAsTheirRgb) {
  // rgba8 and bgra8 as the rgb8 they hold (alpha dropped); uyvy8 as the yuyv8 it reorders.
  const Image rgb = gradient(16, 9, PixelFormat::rgb8);
  for (PixelFormat format : {PixelFormat::rgba8, PixelFormat::bgra8, PixelFormat::bgr8}) {
    EXPECT_TRUE(same_pixels(decode(encode_png(test::in_format(rgb, format).view())), rgb)) << int(format);
  }
  const Image from_yuyv = decode(encode_png(test::in_format(rgb, PixelFormat::yuyv8).view()));
  EXPECT_TRUE(same_pixels(decode(encode_png(test::in_format(rgb, PixelFormat::uyvy8).view())), from_yuyv));
}

TEST(Png, TruncatedOrCorrupt) {
  const auto png = encode_png(test::noise_image(64, 64, 3).view());
  for (std::size_t keep : {std::size_t{8}, std::size_t{20}, std::size_t{40}, png.size() / 2, png.size() - 12}) {
    const std::vector<std::uint8_t> cut(png.begin(), png.begin() + static_cast<std::ptrdiff_t>(keep));
    EXPECT_NE(decode_error(cut).find("PNG"), std::string::npos) << keep;
  }
  // Cut inside the image data: said to be cut short, not libpng's bare "Read Error".
  const std::vector<std::uint8_t> half(png.begin(), png.begin() + static_cast<std::ptrdiff_t>(png.size() / 2));
  EXPECT_EQ(decode_error(half), "truncated PNG: the file ends inside a chunk");
}

TEST(Jpeg, RoundTripIsCloseAndTruncationIsAnError) {
  const Image image = test::rectangle_image(64, 48, 16, 16, 47, 31, 40, 200);
  const Image decoded = decode(encode_jpeg(image.view(), 95));
  ASSERT_EQ(decoded.format(), PixelFormat::grey8);
  ASSERT_EQ(decoded.width(), 64);
  EXPECT_NEAR(decoded.row(24)[32], 200, 6);
  EXPECT_NEAR(decoded.row(2)[2], 40, 6);
  const Image colour = decode(encode_jpeg(gradient(32, 16, PixelFormat::rgb8).view()));
  EXPECT_EQ(colour.format(), PixelFormat::rgb8);

  const auto jpeg = encode_jpeg(test::noise_image(64, 64, 4).view());
  for (std::size_t keep : {std::size_t{3}, std::size_t{100}, jpeg.size() / 2, jpeg.size() - 2}) {
    const std::vector<std::uint8_t> cut(jpeg.begin(), jpeg.begin() + static_cast<std::ptrdiff_t>(keep));
    EXPECT_NE(decode_error(cut).find("JPEG"), std::string::npos) << keep;
  }
}

TEST(ReadImage, FileProblemsHaveClearMessages) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fieldline_io_test";
  std::filesystem::create_directories(dir);
  const auto message = [](const std::string& path) {
    try {
      read_image(path);
    } catch (const ImageFileError& error) {
      return std::string(error.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message((dir / "missing.png").string()), "no such file");
  EXPECT_EQ(message(dir.string()), "is a directory, not an image file");
  std::ofstream(dir / "empty.pgm").close();
  EXPECT_EQ(message((dir / "empty.pgm").string()), "file is empty");
  std::ofstream(dir / "text.png") << "hello, I am not an image";
  EXPECT_NE(message((dir / "text.png").string()).find("unknown image format"), std::string::npos);
  // A PNG named .jpg is read as PNG.
  const auto png = encode_png(gradient(4, 4, PixelFormat::grey8).view());
  std::ofstream(dir / "really_png.jpg", std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  EXPECT_EQ(read_image((dir / "really_png.jpg").string()).width(), 4);
}

// ---- Hardening (issue 13) ---------------------------------------------------------------

std::uint32_t crc32_of(const std::uint8_t* bytes, std::size_t size) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= bytes[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

void put_be32(std::vector<std::uint8_t>& bytes, std::size_t at, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<std::uint8_t>(value >> (24 - 8 * i));
}

std::vector<std::uint8_t> png_chunk(const std::string& type, const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> chunk(8 + data.size() + 4);
  put_be32(chunk, 0, static_cast<std::uint32_t>(data.size()));
  std::copy(type.begin(), type.end(), chunk.begin() + 4);
  std::copy(data.begin(), data.end(), chunk.begin() + 8);
  put_be32(chunk, 8 + data.size(), crc32_of(chunk.data() + 4, 4 + data.size()));
  return chunk;
}

// Decodes `bytes`, expecting a refusal, and returns the largest single allocation made meanwhile.
std::size_t largest_allocation_refusing(const std::vector<std::uint8_t>& bytes) {
  largest_allocation = 0;
  tracking = true;
  bool refused = false;
  try {
    decode(bytes);
  } catch (const ImageFileError&) {
    refused = true;
  }
  tracking = false;
  EXPECT_TRUE(refused);
  return largest_allocation.load();
}

// Defect 8: a small file whose header claims 16384x4096 is refused before the pixels are allocated.
TEST(Hardening, ReadersCheckTheDataCanHoldTheHeaderBeforeAllocating) {
  constexpr std::size_t kSmall = 1 << 20;  // far below the 64 MiB the header asks for
  EXPECT_LT(largest_allocation_refusing(bytes_of("P5\n16384 4096\n255\n")), kSmall);
  EXPECT_LT(largest_allocation_refusing(bytes_of("P6\n16384 4096\n255\n")), kSmall);
  EXPECT_LT(largest_allocation_refusing(bytes_of("P3\n16384 4096\n255\n1 2 3\n")), kSmall);
  EXPECT_LT(largest_allocation_refusing(bytes_of("P2\n16384 4096\n255\n1 2 3\n")), kSmall);
  EXPECT_NE(decode_error(bytes_of("P6\n16384 4096\n255\n")).find("16384x4096"), std::string::npos);
  // A real 16x16 PNG whose IHDR (with a fixed CRC) claims 16384x4096.
  std::vector<std::uint8_t> png = encode_png(gradient(16, 16, PixelFormat::grey8).view());
  put_be32(png, 16, 16384);
  put_be32(png, 20, 4096);
  put_be32(png, 29, crc32_of(png.data() + 12, 17));
  EXPECT_LT(png.size(), 200u);
  EXPECT_LT(largest_allocation_refusing(png), kSmall);
  // A real 16x16 JPEG whose frame header claims 16384x4096.
  std::vector<std::uint8_t> jpeg = encode_jpeg(gradient(16, 16, PixelFormat::rgb8).view(), 90);
  bool patched = false;
  for (std::size_t i = 2; i + 9 < jpeg.size() && !patched; ++i) {
    if (jpeg[i] == 0xFF && (jpeg[i + 1] == 0xC0 || jpeg[i + 1] == 0xC2)) {
      jpeg[i + 5] = 4096 >> 8, jpeg[i + 6] = 0;   // height
      jpeg[i + 7] = 16384 >> 8, jpeg[i + 8] = 0;  // width
      patched = true;
    }
  }
  ASSERT_TRUE(patched);
  EXPECT_LT(jpeg.size(), 1000u);
  EXPECT_LT(largest_allocation_refusing(jpeg), kSmall);
  // Files that do hold their pixels still decode.
  EXPECT_EQ(decode(encode_png(Image(2000, 2000, PixelFormat::grey8, 9).view())).width(), 2000);
  EXPECT_EQ(decode(encode_jpeg(Image(2000, 2000, PixelFormat::rgb8, 9).view(), 90)).width(), 2000);
}

// Defect 13: a PNG without IEND is refused even when IEND's bytes sit inside another chunk.
TEST(Hardening, PngIendIsFoundByWalkingTheChunks) {
  const std::vector<std::uint8_t> png = encode_png(gradient(16, 16, PixelFormat::grey8).view());
  ASSERT_NO_THROW(decode(png));
  std::vector<std::uint8_t> cut(png.begin(), png.end() - 12);  // the IEND chunk removed
  const std::vector<std::uint8_t> iend = png_chunk("IEND", {});
  std::vector<std::uint8_t> text = {'k', 0};
  text.insert(text.end(), iend.begin(), iend.end());
  const std::vector<std::uint8_t> disguised = png_chunk("tEXt", text);
  cut.insert(cut.end(), disguised.begin(), disguised.end());
  EXPECT_NE(decode_error(cut).find("IEND"), std::string::npos) << decode_error(cut);
  // With a real IEND after that chunk, the file is whole.
  cut.insert(cut.end(), iend.begin(), iend.end());
  EXPECT_NO_THROW(decode(cut));
}

// Defect 13: a CMYK JPEG is a valid file of an unsupported kind, not a malformed one.
TEST(Hardening, CmykJpegIsUnsupportedNotMalformed) {
  tjhandle handle = tjInitCompress();
  ASSERT_NE(handle, nullptr);
  std::vector<unsigned char> cmyk(16 * 16 * 4, 100);
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  ASSERT_EQ(tjCompress2(handle, cmyk.data(), 16, 16 * 4, 16, TJPF_CMYK, &buffer, &size, TJSAMP_444, 90, 0), 0);
  const std::vector<std::uint8_t> jpeg(buffer, buffer + size);
  tjFree(buffer);
  tjDestroy(handle);
  const std::string message = decode_error(jpeg);
  EXPECT_NE(message.find("unsupported"), std::string::npos) << message;
  EXPECT_EQ(message.find("malformed"), std::string::npos) << message;
}

// ---- Reading from a path: a buffer at a time (issue 13's memory bound) --------------------

std::string write_temp(const std::string& name, const std::vector<std::uint8_t>& bytes) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fieldline_io_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return path;
}

std::string read_error(const std::string& path) {
  try {
    read_image(path);
  } catch (const ImageFileError& error) {
    return error.what();
  }
  return "(no error)";
}

std::vector<std::uint8_t> ascii_pgm(const Image& grey, const std::string& between) {
  std::string text =
      "P2\n# a comment\n" + std::to_string(grey.width()) + " " + std::to_string(grey.height()) + "\n255\n";
  for (int y = 0; y < grey.height(); ++y)
    for (int x = 0; x < grey.width(); ++x) text += std::to_string(grey.row(y)[x]) + between;
  return bytes_of(text);
}

// A 16-bit binary PGM whose header has an odd length, so that samples straddle the 64 KiB
// boundaries of the file buffer.
std::vector<std::uint8_t> sixteen_bit_pgm(int width, int height) {
  std::vector<std::uint8_t> bytes = bytes_of("P5 " + std::to_string(width) + " " + std::to_string(height) + " 65535\n");
  if (bytes.size() % 2 == 0) bytes.insert(bytes.begin() + 2, ' ');
  for (int i = 0; i < width * height; ++i) {
    const int value = (i * 2654435761u) >> 16;
    bytes.push_back(static_cast<std::uint8_t>(value >> 8));
    bytes.push_back(static_cast<std::uint8_t>(value));
  }
  return bytes;
}

// The reader from a path must give what decoding the same bytes in memory gives: the same
// pixels, or the same refusal. Files of several 64 KiB buffers, and cut at many places.
TEST(ReadImage, AFileDecodesAsItsBytesDoInMemory) {
  const Image grey = test::noise_image(640, 480, 5);
  Image colour(401, 303, PixelFormat::rgb8);  // odd sizes; noise, so that no file compresses much
  std::uint32_t state = 99;
  for (int y = 0; y < colour.height(); ++y)
    for (int x = 0; x < 3 * colour.width(); ++x)
      colour.row(y)[x] = static_cast<std::uint8_t>((state = state * 1664525u + 1013904223u) >> 24);
  tjhandle handle = tjInitCompress();
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  ASSERT_EQ(tjCompress2(handle, colour.data(), colour.width(), static_cast<int>(colour.stride()), colour.height(),
                        TJPF_RGB, &buffer, &size, TJSAMP_444, 95, TJFLAG_PROGRESSIVE),
            0);
  const std::vector<std::uint8_t> progressive(buffer, buffer + size);
  tjFree(buffer);
  tjDestroy(handle);
  const std::vector<std::pair<std::string, std::vector<std::uint8_t>>> files = {
      {"grey.png", encode_png(grey.view())},
      {"colour.png", encode_png(colour.view())},
      {"grey.jpg", encode_jpeg(grey.view(), 80)},
      {"progressive.jpg", progressive},
      {"grey.pgm", encode_pnm(grey.view())},
      {"colour.ppm", encode_pnm(colour.view())},
      {"ascii.pgm", ascii_pgm(grey, " ")},
      {"ascii_lines.pgm", ascii_pgm(grey, "\n#x\n")},
      {"sixteen_bit.pgm", sixteen_bit_pgm(401, 303)},
  };
  for (const auto& [name, bytes] : files) {
    EXPECT_GT(bytes.size(), 2u * (64u << 10)) << name << " spans one buffer only";
    const Image in_memory = decode(bytes);
    EXPECT_TRUE(same_pixels(read_image(write_temp(name, bytes)), in_memory)) << name;
    for (const double fraction : {0.0001, 0.001, 0.3, 0.7, 0.99999}) {
      const std::vector<std::uint8_t> cut(
          bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(fraction * static_cast<double>(bytes.size())));
      const std::string message = read_error(write_temp("cut_" + name, cut));
      if (name != "ascii_lines.pgm" || fraction < 0.9) {  // that one's last bytes are a comment
        EXPECT_NE(message, "(no error)") << name << " cut at " << fraction;
      }
      EXPECT_EQ(message, decode_error(cut)) << name << " cut at " << fraction;
    }
  }
}

// A grey JPEG written with libjpeg's own encoder, for what TurboJPEG 2.1 cannot write (restart
// markers, scan scripts): `configure` sets the compressor up after its defaults.
template <typename Configure>
std::vector<std::uint8_t> libjpeg_grey(const Image& grey, Configure configure) {
  jpeg_compress_struct info{};
  jpeg_error_mgr errors{};
  info.err = jpeg_std_error(&errors);
  jpeg_create_compress(&info);
  unsigned char* out = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&info, &out, &size);
  info.image_width = static_cast<JDIMENSION>(grey.width());
  info.image_height = static_cast<JDIMENSION>(grey.height());
  info.input_components = 1;
  info.in_color_space = JCS_GRAYSCALE;
  jpeg_set_defaults(&info);
  configure(info);
  jpeg_start_compress(&info, TRUE);
  for (int y = 0; y < grey.height(); ++y) {
    JSAMPROW row = const_cast<JSAMPROW>(grey.row(y));
    jpeg_write_scanlines(&info, &row, 1);
  }
  jpeg_finish_compress(&info);
  std::vector<std::uint8_t> bytes(out, out + size);
  jpeg_destroy_compress(&info);
  std::free(out);
  return bytes;
}

// The libjpeg decoder that reads a buffer at a time gives TurboJPEG's pixels exactly (the same
// DCT and upsampling), for every subsampling TurboJPEG names, grey, progressive, restart markers,
// and sizes that are not whole blocks.
TEST(Jpeg, DecodesExactlyAsTurboJpegDoes) {
  tjhandle decompress = tjInitDecompress();
  for (const int subsampling : {TJSAMP_444, TJSAMP_422, TJSAMP_420, TJSAMP_GRAY, TJSAMP_440, TJSAMP_411}) {
    for (const int flags : {0, TJFLAG_PROGRESSIVE}) {
      // A handle of its own for each file: TurboJPEG 2.1 writes a corrupt baseline file (bad
      // Huffman codes) with a handle that wrote a progressive one before.
      tjhandle compress = tjInitCompress();
      const bool grey = subsampling == TJSAMP_GRAY;
      const Image image =
          grey ? test::noise_image(37, 23, 7) : decode(encode_png(gradient(37, 23, PixelFormat::rgb8).view()));
      unsigned char* buffer = nullptr;
      unsigned long size = 0;
      ASSERT_EQ(tjCompress2(compress, image.data(), 37, static_cast<int>(image.stride()), 23,
                            grey ? TJPF_GRAY : TJPF_RGB, &buffer, &size, subsampling, 85, flags),
                0);
      Image expected(37, 23, grey ? PixelFormat::grey8 : PixelFormat::rgb8);
      ASSERT_EQ(tjDecompress2(decompress, buffer, size, expected.data(), 37, static_cast<int>(expected.stride()), 23,
                              grey ? TJPF_GRAY : TJPF_RGB, 0),
                0)
          << tjGetErrorStr2(decompress);
      const Image decoded = decode_image(buffer, size);
      tjFree(buffer);
      tjDestroy(compress);
      EXPECT_TRUE(same_pixels(decoded, expected)) << "subsampling " << subsampling << " flags " << flags;
    }
  }
  // Restart markers every MCU (libjpeg's own encoder: TurboJPEG 2.1 cannot write them), 129x67.
  const std::vector<std::uint8_t> restarts =
      libjpeg_grey(test::noise_image(129, 67, 11), [](jpeg_compress_struct& info) { info.restart_interval = 1; });
  const std::uint8_t first_restart[2] = {0xFF, 0xD0};
  ASSERT_NE(std::search(restarts.begin(), restarts.end(), first_restart, first_restart + 2), restarts.end());
  Image expected(129, 67, PixelFormat::grey8);
  ASSERT_EQ(tjDecompress2(decompress, restarts.data(), restarts.size(), expected.data(), 129, 129, 67, TJPF_GRAY, 0),
            0);
  EXPECT_TRUE(same_pixels(decode(restarts), expected)) << "restart markers";
  tjDestroy(decompress);
}

// A grey progressive JPEG with `refinements` successive-approximation scans for each of the 63
// AC coefficients, each coefficient in its own scans (a valid progression): 1 + 63 * (1 +
// refinements) scans. Written with libjpeg's own scan script.
std::vector<std::uint8_t> many_scan_jpeg(int refinements) {
  std::vector<jpeg_scan_info> scans;
  scans.push_back({1, {0}, 0, 0, 0, 0});
  for (int k = 1; k < 64; ++k) {
    scans.push_back({1, {0}, k, k, 0, refinements});
    for (int a = refinements; a > 0; --a) scans.push_back({1, {0}, k, k, a, a - 1});
  }
  return libjpeg_grey(test::noise_image(16, 16, 3), [&](jpeg_compress_struct& info) {
    info.scan_info = scans.data();
    info.num_scans = static_cast<int>(scans.size());
  });
}

// TurboJPEG's TJFLAG_LIMITSCANS, kept: a progressive file of more than 500 scans is refused (each
// scan is a pass over the image's coefficients, so their number bounds the time).
TEST(Jpeg, MoreThanFiveHundredProgressiveScansAreRefused) {
  const std::vector<std::uint8_t> within = many_scan_jpeg(6);  // 1 + 63 * 7 = 442 scans
  EXPECT_EQ(decode(within).width(), 16);
  const std::vector<std::uint8_t> beyond = many_scan_jpeg(7);  // 1 + 63 * 8 = 505 scans
  EXPECT_NE(decode_error(beyond).find("more than 500 scans"), std::string::npos) << decode_error(beyond);
}

// The ancillary chunks that change the pixels reach libpng (tRNS here: a transparent grey value,
// composited onto black); those that do not are skipped unread, whatever their size.
TEST(Png, PixelChunksAreKeptAndLargeMetadataIsSkipped) {
  const std::vector<std::uint8_t> png = encode_png(Image(8, 8, PixelFormat::grey8, 200).view());
  std::vector<std::uint8_t> transparent(png.begin(), png.begin() + 33);  // signature and IHDR
  const std::vector<std::uint8_t> trns = png_chunk("tRNS", {0, 200});    // grey 200 is transparent
  transparent.insert(transparent.end(), trns.begin(), trns.end());
  transparent.insert(transparent.end(), png.begin() + 33, png.end());
  const Image composited = decode(transparent);
  EXPECT_EQ(composited.row(4)[4], 0) << "tRNS was dropped";
  std::vector<std::uint8_t> text = {'k', 0};
  text.resize(3 << 20, 'a');
  const std::vector<std::uint8_t> big = png_chunk("tEXt", text);
  std::vector<std::uint8_t> with_text(transparent.begin(), transparent.begin() + 33);
  with_text.insert(with_text.end(), big.begin(), big.end());
  with_text.insert(with_text.end(), transparent.begin() + 33, transparent.end());
  EXPECT_TRUE(same_pixels(decode(with_text), composited));
  // (That the text is not read, so costs no memory, is DecodeMemory's test: libpng allocates
  // with malloc, which this binary does not count.)
}

// `png` (as encode_png writes it: signature, IHDR, sRGB, IDAT..., IEND) with its sRGB chunk
// replaced by `chunks`.
std::vector<std::uint8_t> with_chunks(const std::vector<std::uint8_t>& png,
                                      const std::vector<std::vector<std::uint8_t>>& chunks) {
  EXPECT_EQ(std::string(png.begin() + 37, png.begin() + 41), "sRGB");
  std::vector<std::uint8_t> bytes(png.begin(), png.begin() + 33);  // signature and IHDR
  for (const auto& chunk : chunks) bytes.insert(bytes.end(), chunk.begin(), chunk.end());
  bytes.insert(bytes.end(), png.begin() + 33 + 13, png.end());  // after sRGB's 13 bytes
  return bytes;
}

std::vector<std::uint8_t> be32(std::uint32_t value) {
  std::vector<std::uint8_t> bytes(4);
  put_be32(bytes, 0, value);
  return bytes;
}

// libpng's simplified reader on the whole file (no chunk filter), into 8-bit grey or RGB as
// fieldline reads every file.
Image libpng_reference(const std::vector<std::uint8_t>& bytes) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) return {};
  const bool colour = (png.format & PNG_FORMAT_FLAG_COLOR) != 0;
  png.flags |= PNG_IMAGE_FLAG_16BIT_sRGB;
  png.format = colour ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height),
              colour ? PixelFormat::rgb8 : PixelFormat::grey8);
  const png_color black{0, 0, 0};
  if (png_image_finish_read(&png, &black, image.data(), 0, nullptr) == 0) return {};
  return image;
}

// The chunks that change pixels are libpng's to apply, as if nothing were filtered: gamma,
// sRGB, chromaticities, significant bits, and a background chunk (which the simplified reader
// ignores: the background is the caller's). What libpng refuses, it still refuses.
TEST(Png, DecodesAsLibpngOnTheWholeFile) {
  const std::vector<std::uint8_t> colour = encode_png(gradient(24, 8, PixelFormat::rgb8).view());
  const std::vector<std::vector<std::vector<std::uint8_t>>> variants = {
      {png_chunk("gAMA", be32(100000))},  // gamma 1.0: libpng converts to sRGB
      {png_chunk("gAMA", be32(45455))},
      {png_chunk("sRGB", {0})},
      {png_chunk("cHRM",
                 [] {
                   std::vector<std::uint8_t> data;
                   for (std::uint32_t v : {31270u, 32900u, 64000u, 33000u, 30000u, 60000u, 15000u, 6000u}) {
                     const auto b = be32(v);
                     data.insert(data.end(), b.begin(), b.end());
                   }
                   return data;
                 }())},
      {png_chunk("sBIT", {5, 6, 5})},
      {png_chunk("bKGD", {0, 255, 0, 255, 0, 255}), png_chunk("gAMA", be32(100000))},
  };
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const std::vector<std::uint8_t> bytes = with_chunks(colour, variants[v]);
    const Image expected = libpng_reference(bytes);
    ASSERT_FALSE(expected.empty()) << v;
    EXPECT_TRUE(same_pixels(decode(bytes), expected)) << "variant " << v;
  }
  // gamma 1.0 does change the pixels (so that the comparison above can fail).
  EXPECT_FALSE(same_pixels(decode(with_chunks(colour, variants[0])), decode(with_chunks(colour, {}))));
  // A chunk name that is not four letters, and an ancillary chunk before IHDR: refused, by libpng.
  const std::vector<std::uint8_t> bad_name = with_chunks(colour, {png_chunk(std::string("a\x01"
                                                                                        "bc"),
                                                                            {1, 2})});
  EXPECT_TRUE(libpng_reference(bad_name).empty());
  EXPECT_NE(decode_error(bad_name).find("PNG"), std::string::npos) << decode_error(bad_name);
  std::vector<std::uint8_t> text_first(colour.begin(), colour.begin() + 8);
  const std::vector<std::uint8_t> text = png_chunk("tEXt", {'k', 0, 'v'});
  text_first.insert(text_first.end(), text.begin(), text.end());
  text_first.insert(text_first.end(), colour.begin() + 8, colour.end());
  EXPECT_TRUE(libpng_reference(text_first).empty());
  EXPECT_NE(decode_error(text_first).find("IHDR"), std::string::npos) << decode_error(text_first);
}

// `data` as a zlib stream of one stored (uncompressed) deflate block (RFC 1950, 1951).
std::vector<std::uint8_t> zlib_stored(const std::vector<std::uint8_t>& data) {
  const auto length = static_cast<std::uint16_t>(data.size());
  const auto complement = static_cast<std::uint16_t>(~length);
  std::vector<std::uint8_t> bytes = {0x78,
                                     0x01,
                                     0x01,
                                     static_cast<std::uint8_t>(length & 0xFF),
                                     static_cast<std::uint8_t>(length >> 8),
                                     static_cast<std::uint8_t>(complement & 0xFF),
                                     static_cast<std::uint8_t>(complement >> 8)};
  bytes.resize(bytes.size() + data.size());
  std::copy(data.begin(), data.end(), bytes.end() - static_cast<std::ptrdiff_t>(data.size()));
  std::uint32_t a = 1, b = 0;
  for (const std::uint8_t byte : data) {
    a = (a + byte) % 65521;
    b = (b + a) % 65521;
  }
  const auto adler = be32(b << 16 | a);
  bytes.insert(bytes.end(), adler.begin(), adler.end());
  return bytes;
}

// The one difference from libpng on the whole file, on purpose: an ICC profile is skipped (see
// src/io/png.cpp). An invalid one (a 132-byte header without the 'acsp' signature) made libpng
// ignore the gamma chunk after it.
TEST(Png, AnIccProfileIsSkipped) {
  const std::vector<std::uint8_t> colour = encode_png(gradient(24, 8, PixelFormat::rgb8).view());
  const std::vector<std::uint8_t> gamma_one = with_chunks(colour, {png_chunk("gAMA", be32(100000))});
  std::vector<std::uint8_t> header(132, 0);
  header[3] = 132;                                  // the profile's length
  std::vector<std::uint8_t> profile = {'x', 0, 0};  // its name, the name's end, compression method 0
  const std::vector<std::uint8_t> compressed = zlib_stored(header);
  profile.insert(profile.end(), compressed.begin(), compressed.end());
  const std::vector<std::uint8_t> profile_then_gamma =
      with_chunks(colour, {png_chunk("iCCP", profile), png_chunk("gAMA", be32(100000))});
  EXPECT_TRUE(same_pixels(decode(profile_then_gamma), decode(gamma_one)));
  EXPECT_FALSE(same_pixels(libpng_reference(profile_then_gamma), decode(gamma_one)));
}

// A 16-bit PNG written by hand (libpng's simplified writer takes 16-bit data to be linear):
// big-endian samples, rows unfiltered, in one stored deflate block, with `chunks` before IDAT.
std::vector<std::uint8_t> sixteen_bit_png(int width, int height, bool colour, const std::vector<std::uint16_t>& samples,
                                          const std::vector<std::vector<std::uint8_t>>& chunks) {
  std::vector<std::uint8_t> bytes = {137, 80, 78, 71, 13, 10, 26, 10};
  std::vector<std::uint8_t> header = be32(static_cast<std::uint32_t>(width));
  const auto rows = be32(static_cast<std::uint32_t>(height));
  header.insert(header.end(), rows.begin(), rows.end());
  header.insert(header.end(), {16, static_cast<std::uint8_t>(colour ? 2 : 0), 0, 0, 0});
  const auto ihdr = png_chunk("IHDR", header);
  bytes.insert(bytes.end(), ihdr.begin(), ihdr.end());
  for (const auto& chunk : chunks) bytes.insert(bytes.end(), chunk.begin(), chunk.end());
  const std::size_t row_samples = static_cast<std::size_t>(width) * (colour ? 3 : 1);
  std::vector<std::uint8_t> raw;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    if (s % row_samples == 0) raw.push_back(0);  // filter type None
    raw.push_back(static_cast<std::uint8_t>(samples[s] >> 8));
    raw.push_back(static_cast<std::uint8_t>(samples[s] & 0xFF));
  }
  const auto idat = png_chunk("IDAT", zlib_stored(raw));
  bytes.insert(bytes.end(), idat.begin(), idat.end());
  const auto iend = png_chunk("IEND", {});
  bytes.insert(bytes.end(), iend.begin(), iend.end());
  return bytes;
}

// A 16-bit PNG decodes to its stored values scaled to 8 bits, as the same samples in a 16-bit PNM
// do, whether it has no colour chunk or says it is sRGB. (libpng's linear reading made an sRGB
// file's mid grey 32768 come out as 56, and a file without chunks read straight into 8 bits
// takes its samples to be linear: 32768 became 186.) A file that says gamma 1.0 is converted to
// sRGB, as an 8-bit one is. (With an alpha channel or tRNS, libpng composites 16-bit samples
// through its gamma tables, and about 1 in 15 opaque values comes out 1 away from the scaling.)
TEST(Png, SixteenBitFilesKeepTheirStoredValues) {
  for (const bool colour : {false, true}) {
    const int width = 64, height = 3;
    std::vector<std::uint16_t> samples(static_cast<std::size_t>(width) * height * (colour ? 3 : 1));
    for (std::size_t s = 0; s < samples.size(); ++s) samples[s] = static_cast<std::uint16_t>(s * 347 % 65536);
    samples[0] = 32768;
    std::vector<std::uint8_t> pnm = bytes_of(std::string(colour ? "P6 " : "P5 ") + std::to_string(width) + " " +
                                             std::to_string(height) + " 65535\n");
    for (const std::uint16_t sample : samples)
      pnm.insert(pnm.end(), {static_cast<std::uint8_t>(sample >> 8), static_cast<std::uint8_t>(sample & 0xFF)});
    const Image stored = decode(pnm);
    ASSERT_EQ(stored.data()[0], 128);  // 32768 * 255 / 65535 = 127.50, rounded
    for (const auto& chunks : std::vector<std::vector<std::vector<std::uint8_t>>>{
             {}, {png_chunk("sRGB", {0})}, {png_chunk("gAMA", be32(45455))}}) {
      const Image decoded = decode(sixteen_bit_png(width, height, colour, samples, chunks));
      EXPECT_EQ(decoded.format(), colour ? PixelFormat::rgb8 : PixelFormat::grey8);
      EXPECT_TRUE(same_pixels(decoded, stored)) << "colour " << colour << ", " << chunks.size() << " chunks";
    }
    const Image linear = decode(sixteen_bit_png(width, height, colour, samples, {png_chunk("gAMA", be32(100000))}));
    EXPECT_GT(linear.data()[0], 180);  // linear 0.5 is sRGB 0.735
  }
}

// A stream that fails, and a file shorter than its size: a read error, and a truncated file.
TEST(ReadImage, AReadErrorAndAShortFileAreToldApart) {
  const std::vector<std::uint8_t> pgm = encode_pnm(test::noise_image(64, 64, 2).view());
  cookie_io_functions_t failing{};
  failing.read = [](void*, char*, std::size_t) -> ssize_t {
    errno = EIO;
    return -1;
  };
  std::FILE* broken = fopencookie(nullptr, "r", failing);
  ASSERT_NE(broken, nullptr);
  std::string message;
  try {
    detail::decode_image_stream(broken, pgm.size());
  } catch (const ImageFileError& error) {
    message = error.what();
  }
  std::fclose(broken);
  EXPECT_EQ(message, "read error");
  std::vector<std::uint8_t> copy(pgm.begin(), pgm.end() - 100);  // it lost its last 100 bytes
  std::FILE* short_file = fmemopen(copy.data(), copy.size(), "rb");
  ASSERT_NE(short_file, nullptr);
  message.clear();
  try {
    detail::decode_image_stream(short_file, pgm.size());  // the size it had when examined
  } catch (const ImageFileError& error) {
    message = error.what();
  }
  std::fclose(short_file);
  EXPECT_NE(message.find("truncated"), std::string::npos) << message;
}

// Defect 6: the encoders refuse a 0x0 image cleanly (no memset on a null pointer under UBSan).
TEST(Hardening, EncodersRefuseEmptyImagesWithoutUndefinedBehaviour) {
  const Image empty(0, 0, PixelFormat::rgb8);
  EXPECT_THROW(encode_png(empty.view()), ImageFileError);
  EXPECT_THROW(encode_jpeg(empty.view()), ImageFileError);
  EXPECT_THROW(encode_pnm(empty.view()), ImageFileError);
  EXPECT_THROW(encode_png(ImageView{}), ImageFileError);
}

}  // namespace
}  // namespace fieldline::io
