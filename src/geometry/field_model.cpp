#include "fieldline/geometry/field_model.hpp"

#include <cmath>
#include <stdexcept>

namespace fieldline {

namespace {
constexpr double kPi = 3.14159265358979323846;

double letter(const FieldLetters& field, const std::string& key) {
  const auto it = field.letters.find(key);
  if (it == field.letters.end()) throw std::invalid_argument("field letter " + key + " is missing");
  if (!(std::isfinite(it->second) && it->second > 0)) {
    throw std::invalid_argument("field letter " + key + " must be a positive length in metres, got " +
                                std::to_string(it->second));
  }
  return it->second;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("inconsistent field: " + what);
}

// A rectangle's three painted sides in front of one goal line (x = goal_x, facing -sign*x).
void add_box(FieldModel& field, const std::string& name, double goal_x, double sign, double depth, double half_width) {
  const double front = goal_x - sign * depth;
  field.lines.push_back({name + " front", {front, -half_width}, {front, half_width}});
  field.lines.push_back({name + " right side", {goal_x, -half_width}, {front, -half_width}});
  field.lines.push_back({name + " left side", {goal_x, half_width}, {front, half_width}});
}

// Common skeleton: outer lines, halfway line, centre circle, boxes in front of both goals.
// Lengths given here are already line-centre values.
struct CentreGeometry {
  double length, width, line_width;
  double penalty_depth, penalty_half_width;
  double goal_area_depth, goal_area_half_width;
  double circle_radius;
  double corner_radius;  // 0 = none
  double border;
  bool border_from_outer_edge;  // MSL: L from the outer line edge; SPL/KidSize: from the line centre
  double goal_width, goal_depth, goal_height, post_diameter;
};

FieldModel build(const CentreGeometry& g, const std::string& name) {
  require(g.penalty_half_width < g.width / 2, "the penalty area is wider than the field");
  require(g.goal_area_half_width < g.penalty_half_width, "the goal area is wider than the penalty area");
  require(g.goal_area_depth < g.penalty_depth, "the goal area is deeper than the penalty area");
  require(g.penalty_depth < g.length / 2 - g.circle_radius, "the penalty area reaches the centre circle");
  require(g.circle_radius < g.width / 2, "the centre circle is wider than the field");
  require(g.line_width < g.goal_area_depth, "lines are wider than the goal area is deep");
  require(g.goal_width / 2 < g.goal_area_half_width, "the goal is wider than the goal area");
  FieldModel field;
  field.name = name;
  field.line_width = g.line_width;
  field.length = g.length;
  field.width = g.width;
  const double border = g.border + (g.border_from_outer_edge ? g.line_width / 2 : 0.0);
  field.carpet_half_length = g.length / 2 + border;
  field.carpet_half_width = g.width / 2 + border;
  field.goal_width = g.goal_width;
  field.goal_depth = g.goal_depth;
  field.goal_height = g.goal_height;
  field.goal_post_diameter = g.post_diameter;
  const double hx = g.length / 2, hy = g.width / 2;
  field.lines.push_back({"touch line right", {-hx, -hy}, {hx, -hy}});
  field.lines.push_back({"touch line left", {-hx, hy}, {hx, hy}});
  field.lines.push_back({"goal line own", {-hx, -hy}, {-hx, hy}});
  field.lines.push_back({"goal line opponent", {hx, -hy}, {hx, hy}});
  field.lines.push_back({"halfway line", {0, -hy}, {0, hy}});
  add_box(field, "own penalty area", -hx, -1, g.penalty_depth, g.penalty_half_width);
  add_box(field, "opponent penalty area", hx, 1, g.penalty_depth, g.penalty_half_width);
  add_box(field, "own goal area", -hx, -1, g.goal_area_depth, g.goal_area_half_width);
  add_box(field, "opponent goal area", hx, 1, g.goal_area_depth, g.goal_area_half_width);
  field.arcs.push_back({"centre circle", {0, 0}, g.circle_radius, 0, 2 * kPi});
  if (g.corner_radius > 0) {
    field.arcs.push_back({"corner arc own right", {-hx, -hy}, g.corner_radius, 0, kPi / 2});
    field.arcs.push_back({"corner arc own left", {-hx, hy}, g.corner_radius, -kPi / 2, 0});
    field.arcs.push_back({"corner arc opponent right", {hx, -hy}, g.corner_radius, kPi / 2, kPi});
    field.arcs.push_back({"corner arc opponent left", {hx, hy}, g.corner_radius, kPi, 3 * kPi / 2});
  }
  return field;
}

void add_cross(FieldModel& field, const std::string& name, FieldPoint at, double size) {
  field.lines.push_back({name + " (along x)", {at.x - size / 2, at.y}, {at.x + size / 2, at.y}});
  field.lines.push_back({name + " (along y)", {at.x, at.y - size / 2}, {at.x, at.y + size / 2}});
}

}  // namespace

std::vector<std::string> field_preset_names() { return {"msl", "msl18x12", "spl", "kidsize"}; }

FieldLetters field_preset_letters(const std::string& preset) {
  // Sources: ../shared/docs/field-dimensions.md (MSL rulebook 2023 v24.1 via MRA-components,
  // SPL rules setup_environment.tex, Bit-Bots' KidSize config). Metres.
  if (preset == "msl") {
    return {"msl",
            MeasuredTo::outer_line_edge,
            {{"A", 22.0},
             {"B", 14.0},
             {"C", 6.9},
             {"D", 3.9},
             {"E", 2.25},
             {"F", 0.75},
             {"G", 0.75},
             {"H", 4.0},
             {"I", 3.6},
             {"J", 0.15},
             {"K", 0.125},
             {"L", 1.0},
             {"Q", 3.5}}};
  }
  if (preset == "msl18x12") {
    return {"msl",
            MeasuredTo::outer_line_edge,
            {{"A", 18.0},
             {"B", 12.0},
             {"C", 6.5},
             {"D", 3.5},
             {"E", 2.25},
             {"F", 0.75},
             {"G", 0.75},
             {"H", 4.0},
             {"I", 3.0},
             {"J", 0.15},
             {"K", 0.125},
             {"L", 1.0},
             {"Q", 3.5}}};
  }
  if (preset == "spl") {
    return {"spl",
            MeasuredTo::line_centre,
            {{"A", 9.0},
             {"B", 6.0},
             {"C", 0.05},
             {"D", 0.1},
             {"E", 0.6},
             {"F", 2.2},
             {"G", 1.65},
             {"H", 4.0},
             {"I", 1.3},
             {"J", 1.5},
             {"K", 0.7}}};
  }
  if (preset == "kidsize") {
    // Same letters as SPL where the meaning matches; measured to line centres (our assumption: the
    // source is a team's map config, which draws line centres).
    return {"kidsize",
            MeasuredTo::line_centre,
            {{"A", 9.0},
             {"B", 6.0},
             {"C", 0.05},
             {"D", 0.1},
             {"E", 1.0},
             {"F", 3.0},
             {"G", 2.0},
             {"H", 4.0},
             {"I", 1.5},
             {"J", 1.5},
             {"K", 1.0},
             {"goal_width", 1.85}}};
  }
  throw std::invalid_argument("unknown field preset '" + preset + "' (known: msl, msl18x12, spl, kidsize)");
}

FieldModel make_field(const FieldLetters& field, const std::string& name) {
  if (field.league == "msl") {
    // MSL letters include the lines: a length "incl. lines" spans from outer edge to outer edge, so
    // each end moves inwards by half a line width to reach the centre line.
    const double k = letter(field, "K");
    const double edge_to_centre = field.measured_to == MeasuredTo::outer_line_edge ? k : 0.0;
    CentreGeometry g{};
    g.line_width = k;
    g.length = letter(field, "A") - edge_to_centre;
    g.width = letter(field, "B") - edge_to_centre;
    g.penalty_half_width = (letter(field, "C") - edge_to_centre) / 2;
    g.goal_area_half_width = (letter(field, "D") - edge_to_centre) / 2;
    g.penalty_depth = letter(field, "E") - edge_to_centre;
    g.goal_area_depth = letter(field, "F") - edge_to_centre;
    g.corner_radius = letter(field, "G") - edge_to_centre / 2;
    g.circle_radius = (letter(field, "H") - edge_to_centre) / 2;
    g.border = letter(field, "L");
    g.border_from_outer_edge = field.measured_to == MeasuredTo::outer_line_edge;
    g.goal_width = 2.0 + 0.125;  // MSL goal: 2.0 m inside the posts, 1.0 m high, 0.5 m deep
    g.goal_depth = 0.5;
    g.goal_height = 1.0;
    g.post_diameter = 0.125;
    FieldModel model = build(g, name);
    const double spot = letter(field, "J") / 2;
    const double penalty_x = g.length / 2 + edge_to_centre / 2 - letter(field, "I");
    model.spots.push_back({"centre spot", {0, 0}, spot});
    model.spots.push_back({"own penalty spot", {-penalty_x, 0}, spot});
    model.spots.push_back({"opponent penalty spot", {penalty_x, 0}, spot});
    return model;
  }
  if (field.league == "spl" || field.league == "kidsize") {
    if (field.measured_to != MeasuredTo::line_centre) {
      throw std::invalid_argument("SPL and KidSize letters are measured to line centres");
    }
    CentreGeometry g{};
    g.line_width = letter(field, "C");
    g.length = letter(field, "A");
    g.width = letter(field, "B");
    g.goal_area_depth = letter(field, "E");
    g.goal_area_half_width = letter(field, "F") / 2;
    g.penalty_depth = letter(field, "G");
    g.penalty_half_width = letter(field, "H") / 2;
    g.circle_radius = letter(field, "J") / 2;
    g.corner_radius = 0;
    g.border = letter(field, "K");
    g.border_from_outer_edge = false;
    const auto goal = field.letters.find("goal_width");
    g.goal_width = goal != field.letters.end() ? goal->second : 1.6;  // SPL: posts at y = +-0.8 m
    g.goal_depth = 0.5;
    g.goal_height = 0.8;
    g.post_diameter = 0.1;
    FieldModel model = build(g, name);
    const double cross = letter(field, "D");
    const double penalty_x = g.length / 2 - letter(field, "I");
    add_cross(model, "centre mark", {0, 0}, cross);
    add_cross(model, "own penalty mark", {-penalty_x, 0}, cross);
    add_cross(model, "opponent penalty mark", {penalty_x, 0}, cross);
    return model;
  }
  throw std::invalid_argument("unknown league '" + field.league + "' (known: msl, spl, kidsize)");
}

FieldModel field_preset(const std::string& preset) { return make_field(field_preset_letters(preset), preset); }

}  // namespace fieldline
