#pragma once
// Field geometry in metres, stored as line centres: "line coordinates are line centres".
// Field frame: origin at the centre spot, x along the length towards the opponent goal, y to the
// left, z up. The rulebooks measure differently (MSL to the outer line edge, SPL to line centres);
// the conversion happens once, when a model is built from rulebook letters.

#include <map>
#include <string>
#include <vector>

namespace fieldline {

struct FieldPoint {
  double x = 0;  ///< metres
  double y = 0;  ///< metres
};

/// A straight painted line, by its centre line.
struct FieldLine {
  std::string name;
  FieldPoint start;
  FieldPoint end;
};

/// A painted arc, by its centre line: points centre + radius (cos a, sin a), a from start_angle
/// to end_angle (radians, counter-clockwise, end > start).
struct FieldArc {
  std::string name;
  FieldPoint centre;
  double radius = 0;
  double start_angle = 0;
  double end_angle = 0;
};

/// A painted disk (MSL's penalty and centre spots).
struct FieldSpot {
  std::string name;
  FieldPoint centre;
  double radius = 0;
};

/// Rulebook conventions for the letters' lengths.
enum class MeasuredTo { outer_line_edge, line_centre };

struct FieldModel {
  std::string name;
  double line_width = 0;          ///< metres
  double length = 0;              ///< between the goal lines' centres
  double width = 0;               ///< between the touch lines' centres
  double carpet_half_length = 0;  ///< the carpet's edge (the field limits), from the centre
  double carpet_half_width = 0;
  double goal_width = 0;  ///< between the posts' centres
  double goal_depth = 0;
  double goal_height = 0;
  double goal_post_diameter = 0;
  std::vector<FieldLine> lines;
  std::vector<FieldArc> arcs;
  std::vector<FieldSpot> spots;
};

/// The named presets: "msl" (2023 rulebook, 22 x 14 m), "msl18x12" (the Falcons' 2019 venue, as in
/// the real MRA data), "spl" (9 x 6 m), "kidsize" (Humanoid KidSize, 9 x 6 m).
std::vector<std::string> field_preset_names();

/// Rulebook letters of a preset and the convention they are measured in.
struct FieldLetters {
  std::string league;  ///< "msl", "spl" or "kidsize": which letters mean what
  MeasuredTo measured_to = MeasuredTo::outer_line_edge;
  std::map<std::string, double> letters;  ///< metres, e.g. {"A", 22.0}
};

/// The letters of a preset. Throws std::invalid_argument for an unknown name.
FieldLetters field_preset_letters(const std::string& preset);

/// Builds line-centre geometry from letters (missing letters are an error). Validates that every
/// length is positive and finite and that the areas nest (goal area inside penalty area inside the
/// field, circle inside a half). Throws std::invalid_argument naming the letter.
FieldModel make_field(const FieldLetters& letters, const std::string& name);

/// make_field(field_preset_letters(preset), preset).
FieldModel field_preset(const std::string& preset);

}  // namespace fieldline
