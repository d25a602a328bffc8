// Both detectors on buffers as cameras deliver them: a packed grey frame for the paper's method,
// and a NAO's YUYV frame for robust mode. Prints what each found.
//
//   camera_buffers IMAGE   (any PNG/JPEG/PNM file: it stands in for the camera's buffers)
#include <cstdio>
#include <exception>
#include <vector>

#include <fieldline/io/image_file.hpp>
#include <fieldline/paper_detector.hpp>
#include <fieldline/robust_detector.hpp>

int main(int argc, char** argv) try {
  if (argc != 2) {
    std::fprintf(stderr, "usage: camera_buffers IMAGE\n");
    return 2;
  }
  const fieldline::Image file = fieldline::io::read_image(argv[1]);
  fieldline::Image grey_frame, nao_frame;
  fieldline::to_grey(file.view(), grey_frame);  // what a grey camera delivers
  fieldline::to_yuyv(file.view(), nao_frame);   // what a NAO's camera delivers (even width)

  // The paper's method, at its defaults but for the trigger; validated once, in the constructor
  // (std::invalid_argument naming the field when out of range).
  fieldline::PaperParams params;
  params.transitions.trigger = 40;
  fieldline::PaperDetector paper(params);
  fieldline::PaperResult paper_found;  // reused across frames: no allocation after the first
  const std::uint8_t* grey_buffer = grey_frame.data();
  paper.detect(fieldline::ImageView::grey8(grey_buffer, grey_frame.width(), grey_frame.height()), paper_found);
  // Also ImageView::rgb8, ::bgr8, ::rgba8, ::bgra8, ::yuyv8, ::uyvy8 (a stride as the last argument
  // for padded rows) and ImageView::from(buffer, width, height, format, stride).
  for (const fieldline::Segment& s : paper_found.segments) {
    std::printf("paper: (%d, %d) - (%d, %d), counter %d\n", s.start.x, s.start.y, s.end.x, s.end.y, s.count);
  }

  // Robust mode, at its defaults (a camera model would add expected_stripe_widths, see
  // on_your_robot.cpp).
  fieldline::RobustDetector robust;
  fieldline::RobustResult found;
  const std::uint8_t* nao_buffer = nao_frame.data();
  robust.detect(fieldline::ImageView::yuyv8(nao_buffer, nao_frame.width(), nao_frame.height()), found);
  for (const fieldline::RobustSegment& s : found.segments) {
    std::printf("robust: (%.1f, %.1f) - (%.1f, %.1f), width %.1f px, support %d, confidence %.2f\n", s.start.x,
                s.start.y, s.end.x, s.end.y, s.width, s.support, s.confidence);
  }
  std::printf("robust: trigger %d, %zu boundary points, %.0f us\n", found.trigger, found.field_boundary.size(),
              found.timing.total_us);
  return 0;
} catch (const std::exception& error) {
  std::fprintf(stderr, "camera_buffers: %s\n", error.what());
  return 2;
}
