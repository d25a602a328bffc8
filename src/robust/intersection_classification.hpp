#pragma once
// L, T or X from where two lines meet, shared by the detector's intersections
// (field_features.cpp) and their ground truth (../truth/feature_truth.cpp), so that the detector
// and its scorer cannot drift apart on what each type is. Private to the libraries; header only,
// so fieldline_truth (which links fieldline_core) includes it without a new link dependency.

#include <utility>

#include "fieldline/field_features.hpp"

namespace fieldline::detail {

/// The type of the meeting of two lines, from whether each ends there: L where both do, T where
/// one does, X where neither does. For a T the stem (the line that ends) goes first: `first` and
/// `second` (segment indices, line names) are swapped when it is the second.
template <typename Name>
IntersectionType classify_intersection(bool first_ends, bool second_ends, Name& first, Name& second) {
  if (first_ends && second_ends) return IntersectionType::l_corner;
  if (!first_ends && !second_ends) return IntersectionType::x_crossing;
  if (second_ends) std::swap(first, second);
  return IntersectionType::t_junction;
}

}  // namespace fieldline::detail
