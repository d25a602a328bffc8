#pragma once
// The localization params' range checks share one message shape (private to the library):
// "<section>.<field> must be <range>, got <value>".

#include <stdexcept>
#include <string>

namespace fieldline::detail {

inline void require(bool ok, const char* field, const char* range, double value) {
  if (!ok) throw std::invalid_argument(std::string(field) + " must be " + range + ", got " + std::to_string(value));
}

}  // namespace fieldline::detail
