#include <gtest/gtest.h>

#include <turbojpeg.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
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
