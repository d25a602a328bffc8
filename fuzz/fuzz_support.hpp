#pragma once
// Shared by the libFuzzer targets. The oracle of every target: no crash, no sanitizer report, and
// no exception outside the documented refusals (anything else reaches abort() here, which
// libFuzzer reports as a crash); time and memory are bounded by libFuzzer's -timeout and
// -rss_limit_mb (scripts/fuzz.sh).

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

// A file under /tmp holding `size` bytes, for loaders that take a path. One per process.
inline std::string write_temp(const char* stem, const std::uint8_t* data, std::size_t size) {
  const std::string path = std::string("/tmp/") + stem + "." + std::to_string(static_cast<long>(::getpid())) + ".yaml";
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, file) != size) std::abort();
  std::fclose(file);
  return path;
}

}  // namespace fieldline::fuzz
