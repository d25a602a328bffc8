#include "yaml_reading.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace fieldline::config::yaml {

std::string one_line(const std::string& value, std::size_t max_length) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const char c = value[i];
    const auto byte = static_cast<unsigned char>(c);
    // Characters are counted, not bytes: a cut never splits a UTF-8 sequence.
    if ((byte & 0xC0) != 0x80) {
      if (kept == max_length) {
        out += "...";
        break;
      }
      ++kept;
    }
    const auto next = [&](std::size_t k) {
      return i + k < value.size() ? static_cast<unsigned char>(value[i + k]) : 0;
    };
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (byte < 0x20 || byte == 0x7F) {
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xF];
    } else if (byte == 0xC2 && next(1) >= 0x80 && next(1) <= 0x9F) {
      // UTF-8's C1 controls, NEL (U+0085) among them, which some viewers break lines at.
      out += "\\u00";
      out += kHex[next(1) >> 4];
      out += kHex[next(1) & 0xF];
      ++i;
    } else if (byte == 0xE2 && next(1) == 0x80 && (next(2) == 0xA8 || next(2) == 0xA9)) {
      out += next(2) == 0xA8 ? "\\u2028" : "\\u2029";  // Unicode's line and paragraph separators
      i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace fieldline::config::yaml

namespace fieldline::config {

ConfigError::ConfigError(const std::string& message) : std::runtime_error(yaml::one_line(message, std::string::npos)) {}

std::string without_control_characters(const std::string& text) { return yaml::one_line(text, std::string::npos); }

}  // namespace fieldline::config

namespace fieldline::config::yaml {

[[noreturn]] void fail(const std::string& source, const std::string& path, const std::string& problem) {
  // Whatever reached the message (a key, a value, a library's text) is kept on one line.
  throw ConfigError(source + ": " + one_line(path, 200) + ": " + one_line(problem, 300));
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
    throw ConfigError(source + ": malformed YAML: " + what);
  }
}

YAML::Node load_file(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw ConfigError(path + ": cannot open the file");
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
