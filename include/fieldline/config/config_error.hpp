#pragma once
// The one exception every loader of fieldline::config throws.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace fieldline::config {

/// A problem with a file or a value read from one: the message is one line and names the file
/// (or the flag) and the key, e.g. "robust.yaml: stripes.noise_factor: must be in [0.5, 10], got 20".
class ConfigError : public std::runtime_error {
 public:
  /// Control characters in `message` are escaped (\n, \t, \r, \xHH; \u0085, \u2028, \u2029 and
  /// the other C1 controls; bytes that are not UTF-8 as \xHH): a file name read from an input (a
  /// camera file's `mount: ...` reference) may hold any byte, and the message stays one line
  /// whatever reached it. It keeps at most kMaxMessageCharacters characters ("..." after; an
  /// escape counts as one, so at most 6 bytes each).
  explicit ConfigError(const std::string& message);
  static constexpr std::size_t kMaxMessageCharacters = 1200;
  explicit ConfigError(const char* message) : ConfigError(std::string(message)) {}
};

/// `text` with its control characters escaped as in ConfigError's message (\n, \t, \r, \xHH), for
/// callers that build one-line messages of their own (the command line tool's diagnostics).
std::string without_control_characters(const std::string& text);

}  // namespace fieldline::config
