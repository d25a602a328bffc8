#pragma once
// Shared by the libFuzzer targets. The oracle of every target: no crash, no sanitizer report, and
// no exception outside the documented refusals (anything else reaches abort() here, which
// libFuzzer reports as a crash); time and memory are bounded by libFuzzer's -timeout and
// -rss_limit_mb (scripts/fuzz.sh).

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace fieldline::fuzz {

[[noreturn]] inline void unexpected(const char* target, const std::exception& error) {
  std::fprintf(stderr, "%s: an exit-4 class exception escaped: %s\n", target, error.what());
  std::abort();
}

// Bytes of the well-formed UTF-8 sequence at text[i] (RFC 3629, Table 3-7 of Unicode), 0 if there is
// none. Written out here, apart from the library's own check, so that the oracle does not share
// its faults.
inline std::size_t well_formed_utf8_length(const std::string& text, std::size_t i) {
  const auto at = [&](std::size_t k) { return i + k < text.size() ? static_cast<unsigned char>(text[i + k]) : 0; };
  const unsigned lead = at(0);
  if (lead < 0x80) return 1;
  std::size_t length = 0;
  unsigned second_min = 0x80, second_max = 0xBF;
  if (lead >= 0xC2 && lead <= 0xDF) length = 2;
  if (lead >= 0xE0 && lead <= 0xEF) length = 3;
  if (lead >= 0xF0 && lead <= 0xF4) length = 4;
  if (lead == 0xE0) second_min = 0xA0;  // overlong
  if (lead == 0xED) second_max = 0x9F;  // surrogates
  if (lead == 0xF0) second_min = 0x90;  // overlong
  if (lead == 0xF4) second_max = 0x8F;  // above U+10FFFF
  if (length == 0 || at(1) < second_min || at(1) > second_max) return 0;
  for (std::size_t k = 2; k < length; ++k) {
    if (at(k) < 0x80 || at(k) > 0xBF) return 0;
  }
  return length;
}

// A ConfigError's message must be one line whatever the input held: well-formed UTF-8 (a byte that
// is not, such as a Latin-1 NEL 0x85, is a line break to some viewers), no control byte, none of
// UTF-8's C1 controls or line and paragraph separators (U+0085, U+2028, U+2029), and no more than
// kMaxMessageBytes: ConfigError keeps 1200 characters, an escape at most 6 bytes each.
constexpr std::size_t kMaxMessageBytes = 8192;
inline void expect_one_line_message(const char* target, const char* message) {
  const std::string text(message);
  bool one_line = text.size() <= kMaxMessageBytes;
  for (std::size_t i = 0; one_line && i < text.size();) {
    const auto byte = static_cast<unsigned char>(text[i]);
    const auto next = [&](std::size_t k) { return i + k < text.size() ? static_cast<unsigned char>(text[i + k]) : 0; };
    const std::size_t length = well_formed_utf8_length(text, i);
    if (length == 0) one_line = false;
    if (byte < 0x20 || byte == 0x7F) one_line = false;
    if (byte == 0xC2 && next(1) >= 0x80 && next(1) <= 0x9F) one_line = false;
    if (byte == 0xE2 && next(1) == 0x80 && (next(2) == 0xA8 || next(2) == 0xA9)) one_line = false;
    i += length == 0 ? 1 : length;
  }
  if (!one_line) {
    std::fprintf(stderr, "%s: a refusal's message is not one line (%zu bytes)\n", target, text.size());
    std::abort();
  }
}

// FNV-1a of the input: a deterministic choice per input (the same input takes the same path).
inline std::uint64_t hash(const std::uint8_t* data, std::size_t size) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 1099511628211ull;
  return h;
}

// A file holding `size` bytes, for loaders that take a path. One per process, in /dev/shm (tmpfs:
// rewriting a file on a disk-backed /tmp costs more than parsing it) or /tmp where there is none.
inline std::string write_temp(const char* stem, const std::uint8_t* data, std::size_t size) {
  const std::string name = std::string(stem) + "." + std::to_string(static_cast<long>(::getpid())) + ".yaml";
  std::string path = "/dev/shm/" + name;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) {
    path = "/tmp/" + name;
    file = std::fopen(path.c_str(), "wb");
  }
  if (!file) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, file) != size) std::abort();
  std::fclose(file);
  return path;
}

}  // namespace fieldline::fuzz
