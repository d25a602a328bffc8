// Detects the edges of a drawn rectangle through the installed headers and libraries.
#include <fieldline/io/image_file.hpp>
#include <fieldline/paper_detector.hpp>
#include <fieldline/version.hpp>

#include <cstdio>

int main() {
  fieldline::Image image(320, 200, fieldline::PixelFormat::grey8, 40);
  for (int y = 40; y < 160; ++y)
    for (int x = 60; x < 260; ++x) image.row(y)[x] = 200;
  const auto png = fieldline::io::encode_png(image.view());
  const fieldline::Image decoded = fieldline::io::decode_image(png.data(), png.size());
  fieldline::PaperDetector detector;
  fieldline::PaperResult result;
  detector.detect(decoded.view(), result);
  std::printf("fieldline %s: %zu segments\n", fieldline::kVersion, result.segments.size());
  return result.segments.empty() ? 1 : 0;
}
