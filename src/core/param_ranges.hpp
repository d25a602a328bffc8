#pragma once
// validate() from the parameter tables (fieldline/params_table.hpp): every field in its range,
// with one message shape for all of them.

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "fieldline/params_table.hpp"

namespace fieldline::detail {

/// A number as a user would write it, in the fewest digits that read back to exactly the same
/// double: 20, 0.5, 1e+09, 1048576 (not 1.04858e+06: a range's end must be the real one), nan.
inline std::string param_number_text(double value) {
  std::string text;
  for (int precision = 6; precision <= 17; ++precision) {
    std::ostringstream out;
    out.precision(precision);
    out << value;
    text = out.str();
    if (std::strtod(text.c_str(), nullptr) == value) break;
  }
  return text;
}

/// "0..255", or "(0, 1]" for a range open at its lower end.
inline std::string param_range_text(const ParamInfo& info) {
  if (info.min_exclusive) return "(" + param_number_text(info.min) + ", " + param_number_text(info.max) + "]";
  return param_number_text(info.min) + ".." + param_number_text(info.max);
}

struct ParamRangeCheck {
  template <typename T>
  void operator()(const ParamInfo& info, const T& value) const {
    if constexpr (std::is_enum_v<T>) {
      int count = 0;
      while (info.choices[count] != nullptr) ++count;
      const auto index = static_cast<int>(value);
      if (index < 0 || index >= count) {
        throw std::invalid_argument(std::string(info.section) + "." + info.key + " has no value " +
                                    std::to_string(index));
      }
    } else if constexpr (!std::is_same_v<T, bool>) {
      const double v = static_cast<double>(value);
      // Written so that NaN fails.
      const bool above_min = info.min_exclusive ? v > info.min : v >= info.min;
      if (!(above_min && v <= info.max)) {
        throw std::invalid_argument(std::string(info.section) + "." + info.key + " must be in " +
                                    param_range_text(info) + ", got " + param_number_text(v));
      }
    }
  }
};

/// Throws std::invalid_argument naming the first field outside its range.
template <typename Params>
void check_param_ranges(const Params& params) {
  for_each_param(params, ParamRangeCheck{});
}

}  // namespace fieldline::detail
