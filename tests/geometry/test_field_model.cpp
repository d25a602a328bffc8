#include <gtest/gtest.h>

#include <stdexcept>

#include "fieldline/geometry/field_model.hpp"

namespace fieldline {
namespace {

const FieldLine& line(const FieldModel& field, const std::string& name) {
  for (const FieldLine& l : field.lines)
    if (l.name == name) return l;
  throw std::runtime_error("no line " + name);
}

const FieldArc& arc(const FieldModel& field, const std::string& name) {
  for (const FieldArc& a : field.arcs)
    if (a.name == name) return a;
  throw std::runtime_error("no arc " + name);
}

TEST(FieldModel, MslOuterEdgeLettersBecomeLineCentres) {
  const FieldModel msl = field_preset("msl");
  EXPECT_DOUBLE_EQ(msl.line_width, 0.125);
  // A/2 - K/2 = 11 - 0.0625 and B/2 - K/2 = 7 - 0.0625 (the MRA data's 10.9375 and 6.9375).
  EXPECT_DOUBLE_EQ(line(msl, "goal line opponent").start.x, 10.9375);
  EXPECT_DOUBLE_EQ(line(msl, "touch line left").start.y, 6.9375);
  EXPECT_DOUBLE_EQ(line(msl, "touch line right").start.y, -6.9375);
  EXPECT_DOUBLE_EQ(line(msl, "halfway line").start.x, 0.0);
  // Penalty area: front line's outer edge E = 2.25 m in from the goal line's outer edge (11 m):
  // centre at 11 - 2.25 + 0.0625 = 8.8125; sides at +-(C/2 - K/2) = +-3.3875.
  EXPECT_DOUBLE_EQ(line(msl, "opponent penalty area front").start.x, 8.8125);
  EXPECT_DOUBLE_EQ(line(msl, "opponent penalty area left side").start.y, 3.3875);
  // Goal area: 11 - 0.75 + 0.0625 = 10.3125; sides +-(3.9/2 - 0.0625) = +-1.8875.
  EXPECT_DOUBLE_EQ(line(msl, "own goal area front").start.x, -10.3125);
  EXPECT_DOUBLE_EQ(line(msl, "own goal area left side").start.y, 1.8875);
  // Centre circle: diameter 4 m to the outer edge, centre radius 2 - 0.0625.
  EXPECT_DOUBLE_EQ(arc(msl, "centre circle").radius, 1.9375);
  EXPECT_DOUBLE_EQ(arc(msl, "corner arc own right").radius, 0.6875);
  // Carpet: 1 m beyond the outer line edge.
  EXPECT_DOUBLE_EQ(msl.carpet_half_length, 12.0);
  EXPECT_DOUBLE_EQ(msl.carpet_half_width, 8.0);
  // Penalty spot 3.6 m from the goal line's outer edge.
  EXPECT_DOUBLE_EQ(msl.spots[2].centre.x, 11.0 - 3.6);
}

TEST(FieldModel, SplLettersAreAlreadyLineCentres) {
  const FieldModel spl = field_preset("spl");
  // B-Human's fieldDimensions.cfg: goal line 4500, touch line 3000, penalty area 2850, goal area 3900 (mm).
  EXPECT_DOUBLE_EQ(line(spl, "goal line opponent").start.x, 4.5);
  EXPECT_DOUBLE_EQ(line(spl, "touch line left").start.y, 3.0);
  EXPECT_DOUBLE_EQ(line(spl, "opponent penalty area front").start.x, 2.85);
  EXPECT_DOUBLE_EQ(line(spl, "opponent goal area front").start.x, 3.9);
  EXPECT_DOUBLE_EQ(line(spl, "opponent penalty area left side").start.y, 2.0);
  EXPECT_DOUBLE_EQ(arc(spl, "centre circle").radius, 0.75);
  EXPECT_DOUBLE_EQ(spl.carpet_half_length, 5.2);  // 10.4 x 7.4 m of carpet
  EXPECT_DOUBLE_EQ(spl.carpet_half_width, 3.7);
  EXPECT_EQ(spl.arcs.size(), 1u);  // no corner arcs
  // Penalty cross at 4.5 - 1.3 = 3.2 m: two 0.1 m strokes.
  EXPECT_DOUBLE_EQ(line(spl, "opponent penalty mark (along x)").start.x, 3.15);
}

TEST(FieldModel, OtherPresets) {
  const FieldModel venue = field_preset("msl18x12");
  EXPECT_DOUBLE_EQ(line(venue, "goal line opponent").start.x, 8.9375);
  const FieldModel kid = field_preset("kidsize");
  EXPECT_DOUBLE_EQ(line(kid, "opponent penalty area front").start.x, 2.5);
  EXPECT_DOUBLE_EQ(kid.goal_width, 1.85);
  EXPECT_THROW(field_preset("rugby"), std::invalid_argument);
}

TEST(FieldModel, LettersAreValidated) {
  FieldLetters letters = field_preset_letters("msl");
  letters.letters["K"] = -0.1;
  EXPECT_THROW(make_field(letters, "bad"), std::invalid_argument);
  letters = field_preset_letters("msl");
  letters.letters.erase("H");
  EXPECT_THROW(make_field(letters, "bad"), std::invalid_argument);
  letters = field_preset_letters("msl");
  letters.letters["D"] = 8.0;  // goal area wider than the penalty area
  try {
    make_field(letters, "bad");
    FAIL() << "no error";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("goal area is wider than the penalty area"), std::string::npos);
  }
  letters = field_preset_letters("spl");
  letters.measured_to = MeasuredTo::outer_line_edge;
  EXPECT_THROW(make_field(letters, "bad"), std::invalid_argument);
}

}  // namespace
}  // namespace fieldline
