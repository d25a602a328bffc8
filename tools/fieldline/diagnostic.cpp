#include "diagnostic.hpp"

#include <fieldline/config/config_error.hpp>

namespace fieldline::cli {

std::string diagnostic_line(const std::string& text) {
  return "fieldline: " + config::without_control_characters(text) + "\n";
}

}  // namespace fieldline::cli
