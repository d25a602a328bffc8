#pragma once
// The one exception every loader of fieldline::config throws.

#include <stdexcept>

namespace fieldline::config {

/// A problem with a file or a value read from one: the message is one line and names the file
/// (or the flag) and the key, e.g. "robust.yaml: stripes.noise_factor: must be in [0.5, 10], got 20".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace fieldline::config
