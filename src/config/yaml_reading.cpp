#include "yaml_reading.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace fieldline::config::yaml {

namespace {

// The length of the well-formed UTF-8 sequence at value[i] (RFC 3629: no overlong forms, no
// surrogates, nothing past U+10FFFF), or 0 if the byte there does not start one.
std::size_t utf8_sequence_length(const std::string& value, std::size_t i) {
  const auto at = [&](std::size_t k) {
    return i + k < value.size() ? int{static_cast<unsigned char>(value[i + k])} : 0;
  };
  const auto continues = [&](std::size_t k, int low = 0x80, int high = 0xBF) { return at(k) >= low && at(k) <= high; };
  const int lead = at(0);
  if (lead >= 0xC2 && lead <= 0xDF) return continues(1) ? 2 : 0;
  if (lead >= 0xE0 && lead <= 0xEF) {
    const bool second = lead == 0xE0 ? continues(1, 0xA0) : lead == 0xED ? continues(1, 0x80, 0x9F) : continues(1);
    return second && continues(2) ? 3 : 0;
  }
  if (lead >= 0xF0 && lead <= 0xF4) {
    const bool second = lead == 0xF0 ? continues(1, 0x90) : lead == 0xF4 ? continues(1, 0x80, 0x8F) : continues(1);
    return second && continues(2) && continues(3) ? 4 : 0;
  }
  return 0;
}

}  // namespace

std::string one_line(const std::string& value, std::size_t max_length) {
  static constexpr char kHex[] = "0123456789abcdef";
  const auto escape = [&](std::string& out, const char* prefix, unsigned char byte) {
    out += prefix;
    out += kHex[byte >> 4];
    out += kHex[byte & 0xF];
  };
  std::string out;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < value.size(); ++i) {
    // Characters are counted, not bytes: a cut never splits a UTF-8 sequence.
    if (kept == max_length) {
      out += "...";
      break;
    }
    ++kept;
    const char c = value[i];
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (byte < 0x20 || byte == 0x7F) {
      escape(out, "\\x", byte);
    } else if (byte < 0x80) {
      out += c;
    } else if (const std::size_t length = utf8_sequence_length(value, i); length == 0) {
      escape(out, "\\x", byte);  // not UTF-8 (a Latin-1 file name's NEL, 0x85, among others)
    } else {
      const auto second = static_cast<unsigned char>(value[i + 1]);
      if (byte == 0xC2 && second <= 0x9F) {
        escape(out, "\\u00", second);  // UTF-8's C1 controls, NEL (U+0085) among them
      } else if (byte == 0xE2 && second == 0x80 && (value[i + 2] == '\xA8' || value[i + 2] == '\xA9')) {
        out += value[i + 2] == '\xA8' ? "\\u2028" : "\\u2029";  // Unicode's line and paragraph separators
      } else {
        out.append(value, i, length);
      }
      i += length - 1;
    }
  }
  return out;
}

}  // namespace fieldline::config::yaml

namespace fieldline::config {

ConfigError::ConfigError(const std::string& message)
    : std::runtime_error(yaml::one_line(message, kMaxMessageCharacters)) {}

std::string without_control_characters(const std::string& text) { return yaml::one_line(text, std::string::npos); }

}  // namespace fieldline::config

namespace fieldline::config::yaml {

[[noreturn]] void fail(const std::string& source, const std::string& path, const std::string& problem) {
  // Whatever reached the message (a key, a value, a library's text) is kept on one line.
  throw ConfigError(one_line(source, kMaxPathCharacters) + ": " + one_line(path, 200) + ": " + one_line(problem, 300));
}

std::string text(const YAML::Node& node, const std::string& source, const std::string& path) {
  if (!node.IsScalar()) fail(source, path, "expected a single value");
  return node.Scalar();
}

int integer(const YAML::Node& node, const std::string& source, const std::string& path) {
  const std::string value_text = text(node, source, path);
  errno = 0;
  char* end = nullptr;
  const long value = std::strtol(value_text.c_str(), &end, 10);
  if (value_text.empty() || *end != '\0') fail(source, path, "expected an integer, got '" + one_line(value_text) + "'");
  if (errno == ERANGE || value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max()) {
    fail(source, path, "integer '" + one_line(value_text) + "' is out of range");
  }
  return static_cast<int>(value);
}

double number(const YAML::Node& node, const std::string& source, const std::string& path) {
  const std::string value_text = text(node, source, path);
  // YAML 1.2 spellings of the special values; validate() rejects them with a clear message.
  if (value_text == ".nan" || value_text == ".NaN" || value_text == ".NAN")
    return std::numeric_limits<double>::quiet_NaN();
  if (value_text == ".inf" || value_text == "+.inf" || value_text == ".Inf")
    return std::numeric_limits<double>::infinity();
  if (value_text == "-.inf" || value_text == "-.Inf") return -std::numeric_limits<double>::infinity();
  char* end = nullptr;
  const double value = std::strtod(value_text.c_str(), &end);
  if (value_text.empty() || *end != '\0') fail(source, path, "expected a number, got '" + one_line(value_text) + "'");
  return value;
}

bool boolean(const YAML::Node& node, const std::string& source, const std::string& path) {
  const std::string value = text(node, source, path);
  if (value == "true" || value == "yes" || value == "on") return true;
  if (value == "false" || value == "no" || value == "off") return false;
  fail(source, path, "expected true or false, got '" + one_line(value) + "'");
}

YAML::Node member(const YAML::Node& node, const std::string& key) {
  if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  for (const auto& entry : node) {
    if (entry.first.IsScalar() && entry.first.Scalar() == key) return entry.second;
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

YAML::Node parse(const std::string& yaml_text, const std::string& source) {
  try {
    // cv::FileStorage's "%YAML:1.0" first line is not a standard directive; yaml-cpp skips it
    // (ConfigFiles.OpenCvCalibrationYamlAsFileStorageWritesIt reads such a file).
    return YAML::Load(yaml_text);
  } catch (const YAML::Exception& error) {
    // error.what() already carries "yaml-cpp: error at line L, column C: ...".
    std::string what = error.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    throw ConfigError(one_line(source, kMaxPathCharacters) + ": malformed YAML: " + what);
  }
}

YAML::Node load_file(const std::string& path) {
  std::ifstream file(path);
  // The path may come from inside another file (a camera's `mount: PATH`), of any length.
  if (!file) throw ConfigError(one_line(path, kMaxPathCharacters) + ": cannot open the file");
  std::ostringstream content;
  content << file.rdbuf();
  return parse(content.str(), path);
}

std::vector<double> parse_numbers(const std::string& text, char separator, std::size_t count, const std::string& what) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find(separator, start);
    const std::string item = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    char* stop = nullptr;
    const double value = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0' || !std::isfinite(value)) break;
    values.push_back(value);
    if (end == std::string::npos) {
      if (values.size() == count) return values;
      break;
    }
    start = end + 1;
  }
  throw ConfigError(what + " '" + yaml::one_line(text) + "' is malformed");
}

}  // namespace fieldline::config::yaml
