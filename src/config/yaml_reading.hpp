#pragma once
// Strict YAML reading shared by every file fieldline::config reads (private to the library): exact types, full key
// paths in messages, unknown keys rejected.

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "fieldline/config/config_error.hpp"

namespace fieldline::config::yaml {

/// A value from a file made fit for a one-line message: control characters (a block scalar's
/// newlines) escaped as \n, \t or \xHH, UTF-8's C1 controls and line and paragraph separators as
/// \u0085, \u2028 and the like, every byte that is not part of well-formed UTF-8 as \xHH, and at
/// most `max_length` characters kept ("..." after; a cut never splits a UTF-8 sequence). A
/// backslash stays as it is, so that escaping twice (a message built from escaped values, then
/// escaped whole by ConfigError) changes nothing.
std::string one_line(const std::string& value, std::size_t max_length = 60);
/// A file's path in a message is cut here: it may come from inside another file, of any length, and
/// what follows it (the problem) must stay within ConfigError::kMaxMessageCharacters.
constexpr std::size_t kMaxPathCharacters = 400;

[[noreturn]] void fail(const std::string& source, const std::string& path, const std::string& problem);
std::string text(const YAML::Node& node, const std::string& source, const std::string& path);
int integer(const YAML::Node& node, const std::string& source, const std::string& path);
/// Accepts YAML's .nan/.inf spellings (range checks reject them later, with a clear message).
double number(const YAML::Node& node, const std::string& source, const std::string& path);
bool boolean(const YAML::Node& node, const std::string& source, const std::string& path);
/// The value of `key` in a mapping, or an undefined node (false in a condition) when `node` is not a
/// mapping or has no such plain key. Never throws: unlike yaml-cpp's operator[], it does not
/// compare `key` with list or mapping keys (`? [a, b]`).
YAML::Node member(const YAML::Node& node, const std::string& key);
/// Parses `yaml_text`; malformed YAML becomes a one-line ConfigError naming `source`.
YAML::Node parse(const std::string& yaml_text, const std::string& source);
/// Reads and parses a file.
YAML::Node load_file(const std::string& path);

/// Calls `handle(key, value, path)` for each entry of a mapping; `handle` returns false for an
/// unknown key, which is then reported with its full path.
template <typename Handler>
void for_each_key(const YAML::Node& map, const std::string& source, const std::string& prefix, Handler handle) {
  if (!map.IsMap()) fail(source, prefix.empty() ? std::string("(top level)") : prefix, "expected a mapping of keys");
  for (const auto& entry : map) {
    // A key may be any node in YAML (`? [a, b]`); ours are all plain names.
    if (!entry.first.IsScalar()) {
      fail(source, prefix.empty() ? std::string("(top level)") : prefix,
           "a key must be a plain name, not a list or mapping");
    }
    const std::string key = entry.first.Scalar();
    const std::string path = prefix.empty() ? one_line(key) : prefix + "." + one_line(key);
    if (!handle(key, entry.second, path)) fail(source, path, "unknown key");
  }
}

/// `build()`, with the library's std::invalid_argument (a value out of range) turned into a
/// ConfigError naming `source`.
template <typename Build>
auto wrap_invalid(const std::string& source, Build build) {
  try {
    return build();
  } catch (const std::invalid_argument& error) {
    throw ConfigError(source + ": " + yaml::one_line(error.what(), 300));
  }
}

/// `count` finite numbers separated by `separator` ("1.5,2,0.3"); `what` names the value in the
/// ConfigError otherwise.
std::vector<double> parse_numbers(const std::string& text, char separator, std::size_t count, const std::string& what);

}  // namespace fieldline::config::yaml
