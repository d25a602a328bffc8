#include "batch.hpp"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "fieldline/config/config_error.hpp"
#include "fieldline/io/image_file.hpp"

namespace fieldline::cli {

namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void on_interrupt(int signal_number) {
  g_interrupted.store(true);
  // A second Ctrl-C ends the process at once, as users expect of a stuck job.
  std::signal(signal_number, SIG_DFL);
}

bool looks_like_image(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::uint8_t head[16] = {};
  file.read(reinterpret_cast<char*>(head), sizeof head);
  return io::sniff_format(head, static_cast<std::size_t>(file.gcount())) != io::FileFormat::unknown;
}

// "frames/%05d.png" -> ("frames/", 5, ".png"); false when `text` has no single %d or %0Nd.
bool split_pattern(const std::string& text, std::string& before, int& digits, std::string& after) {
  const std::size_t percent = text.find('%');
  if (percent == std::string::npos) return false;
  std::size_t at = percent + 1;
  digits = 0;
  if (at < text.size() && text[at] == '0') {
    ++at;
    while (at < text.size() && text[at] >= '0' && text[at] <= '9') digits = digits * 10 + (text[at++] - '0');
  }
  if (at >= text.size() || text[at] != 'd' || digits > 12) return false;
  before = text.substr(0, percent);
  after = text.substr(at + 1);
  return after.find('%') == std::string::npos;
}

std::string numbered(const std::string& before, int digits, long long number, const std::string& after) {
  std::string n = std::to_string(number);
  if (static_cast<int>(n.size()) < digits) n.insert(0, static_cast<std::size_t>(digits) - n.size(), '0');
  return before + n + after;
}

double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

ExpandedInputs expand_inputs(const std::vector<std::string>& arguments) {
  ExpandedInputs inputs;
  for (const std::string& argument : arguments) {
    std::error_code error;
    if (std::filesystem::is_directory(argument, error)) {
      std::vector<std::filesystem::path> files;
      for (const auto& entry : std::filesystem::directory_iterator(argument, error)) {
        if (entry.is_regular_file(error)) files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());
      const std::size_t before_folder = inputs.files.size();
      std::size_t skipped = 0;
      for (const auto& file : files) {
        if (looks_like_image(file)) {
          inputs.files.push_back(file.string());
        } else {
          ++skipped;
        }
      }
      if (inputs.files.size() == before_folder) {
        throw config::ConfigError(argument + ": no images in the folder (" + std::to_string(skipped) +
                                  (skipped == 1 ? " other file)" : " other files)"));
      }
      if (skipped > 0) {
        inputs.notes.push_back(argument + ": " + std::to_string(skipped) +
                               (skipped == 1 ? " file that is not an image" : " files that are not images") +
                               " skipped");
      }
      continue;
    }
    std::string before, after;
    int digits = 0;
    if (!std::filesystem::exists(argument, error) && split_pattern(argument, before, digits, after)) {
      long long number = 0;
      while (number <= 4 && !std::filesystem::exists(numbered(before, digits, number, after), error)) ++number;
      if (number > 4) {
        throw config::ConfigError(argument + ": no frames (the pattern's first number must be 0 to 4)");
      }
      for (; std::filesystem::exists(numbered(before, digits, number, after), error); ++number) {
        inputs.files.push_back(numbered(before, digits, number, after));
      }
      continue;
    }
    inputs.files.push_back(argument);
  }
  return inputs;
}

void install_interrupt_handlers() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}

bool interrupted() { return g_interrupted.load(std::memory_order_relaxed); }

void reset_interrupted() { g_interrupted.store(false); }

int worker_count(int requested) {
  if (requested > 0) return requested;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores == 0 ? 1 : static_cast<int>(cores);
}

Progress::Progress(std::string label, std::size_t total, bool quiet)
    : label_(config::without_control_characters(label)),  // a suite or --cmd name must not break the redraw
      total_(total),
      enabled_(!quiet && ::isatty(STDERR_FILENO) == 1),
      start_(seconds_now()) {}

Progress::~Progress() {
  if (enabled_ && last_draw_ >= 0) std::fprintf(stderr, "\r\033[K");
}

void Progress::advance() {
  ++done_;
  if (enabled_) draw(done_ == total_);
}

void Progress::draw(bool final) {
  const double now = seconds_now();
  if (!final && last_draw_ >= 0 && now - last_draw_ < 0.2) return;
  last_draw_ = now;
  const double elapsed = std::max(now - start_, 1e-9);
  const double rate = static_cast<double>(done_) / elapsed;
  const double left = rate > 0 && total_ > done_ ? static_cast<double>(total_ - done_) / rate : 0;
  std::fprintf(stderr, "\r\033[K%s %zu/%zu, %.1f/s, %.0f s left", label_.c_str(), done_, total_, rate, left);
  std::fflush(stderr);
}

}  // namespace fieldline::cli
