// The parameter tables (fieldline/params_table.hpp) drive validate(), the YAML reader, the JSON
// echo and the README's tables: each test walks every row, so a field the table names but a
// consumer forgets fails here.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "fieldline/config/detector_config.hpp"
#include "fieldline/params_table.hpp"

namespace fieldline {
namespace {

// A value of the field's type that differs from `current` and lies in the row's range.
template <typename Field>
Field other_value(const ParamInfo& info, Field current) {
  if constexpr (std::is_same_v<Field, bool>) {
    return !current;
  } else if constexpr (std::is_enum_v<Field>) {
    return static_cast<Field>(static_cast<int>(current) == 0 ? 1 : 0);
  } else if constexpr (std::is_integral_v<Field>) {
    return current < info.max ? current + 1 : current - 1;
  } else {
    return current < info.max ? (current + info.max) / 2 : (current + info.min) / 2;
  }
}

template <typename Field>
std::string yaml_value(const ParamInfo& info, Field value) {
  if constexpr (std::is_same_v<Field, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_enum_v<Field>) {
    return info.choices[static_cast<int>(value)];
  } else {
    std::ostringstream text;
    text.precision(17);
    text << value;
    return text.str();
  }
}

template <typename Params>
int row_count() {
  int rows = 0;
  const Params defaults{};
  for_each_param(defaults, [&](const ParamInfo&, const auto&) { ++rows; });
  return rows;
}

// Sets row `row` of `params` through the table.
template <typename Params, typename Set>
void with_row(Params& params, int row, Set set) {
  int index = 0;
  for_each_param(params, [&](const ParamInfo& info, auto& field) {
    if (index++ == row) set(info, field);
  });
}

template <typename Params>
std::string message_of(const Params& params) {
  try {
    validate(params);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

template <typename Params>
void expect_every_range_checked() {
  const Params defaults{};
  EXPECT_EQ(message_of(defaults), "");
  for (int row = 0; row < row_count<Params>(); ++row) {
    Params params;
    std::string name;
    bool numeric = false;
    with_row(params, row, [&](const ParamInfo& info, auto& field) {
      using Field = std::decay_t<decltype(field)>;
      name = std::string(info.section) + "." + info.key;
      if constexpr (std::is_arithmetic_v<Field> && !std::is_same_v<Field, bool>) {
        numeric = true;
        field = static_cast<Field>(info.max + 1);
      }
    });
    if (!numeric) continue;
    const std::string message = message_of(params);
    EXPECT_NE(message.find(name + " must be in"), std::string::npos) << name << ": " << message;
    // The message's range reads back to the table's ends exactly (1048576, not 1.04858e+06).
    double min = std::nan(""), max = std::nan("");
    with_row(params, row, [&](const ParamInfo& info, auto&) { min = info.min, max = info.max; });
    const std::size_t in = message.find(" must be in ");
    if (in != std::string::npos) {
      const char* text = message.c_str() + in + std::strlen(" must be in ");
      if (*text == '(') ++text;  // "(min, max]"
      char* end = nullptr;
      EXPECT_EQ(std::strtod(text, &end), min) << message;
      while (*end == '.' || *end == ',' || *end == ' ') ++end;
      EXPECT_EQ(std::strtod(end, nullptr), max) << message;
    }
    // Both ends of the range are accepted (trigger_max may not be below trigger_min).
    for (const bool at_max : {false, true}) {
      Params edge;
      edge.stripes.trigger_max = 255;
      with_row(edge, row, [&](const ParamInfo& info, auto& field) {
        using Field = std::decay_t<decltype(field)>;
        if constexpr (std::is_arithmetic_v<Field> && !std::is_same_v<Field, bool>) {
          const double end = at_max ? info.max : info.min;
          field = static_cast<Field>(info.min_exclusive && !at_max ? end + 1e-6 : end);
        }
      });
      if (name == "stripes.trigger_min" || name == "stripes.trigger_max") edge.stripes.trigger_min = 1;
      if (name == "stripes.trigger_min" && at_max) edge.stripes.trigger_min = 255;
      EXPECT_EQ(message_of(edge), "") << name << (at_max ? " at its max" : " at its min");
    }
  }
}

// RobustParams holds StripeParams; PaperParams has no stripes, so a stand-in keeps one template.
struct PaperWithStripes : PaperParams {
  StripeParams stripes;
};
void validate(const PaperWithStripes& params) { fieldline::validate(static_cast<const PaperParams&>(params)); }
template <typename P, typename Visit, detail::EnableFor<P, PaperWithStripes> = 0>
void for_each_param(P& p, Visit&& visit) {
  fieldline::for_each_param(static_cast<std::conditional_t<std::is_const_v<P>, const PaperParams, PaperParams>&>(p),
                            visit);
}

TEST(ParamsTable, ValidateChecksEveryRobustRowAgainstItsRange) { expect_every_range_checked<RobustParams>(); }
TEST(ParamsTable, ValidateChecksEveryPaperRowAgainstItsRange) { expect_every_range_checked<PaperWithStripes>(); }

TEST(ParamsTable, ALargeCapIsPrintedInFull) {
  // Six significant digits made it "1..1.04858e+06", and scripts/worst_case.sh, which reads the
  // caps from this message, ran robust mode with max_candidates 1.
  RobustParams params;
  params.stripes.max_candidates = 0;
  EXPECT_EQ(message_of(params), "stripes.max_candidates must be in 1..1048576, got 0");
  params = RobustParams{};
  params.stripes.max_width_top = 0.1234567;
  EXPECT_EQ(message_of(params), "stripes.max_width_top must be in 1..4096, got 0.1234567");
}

TEST(ParamsTable, TheBoxRadiusCapInTheMessageIsTheOneChecked) {
  RobustParams params;
  params.stripes.box_radius_max = kMaxStripeBoxRadius + 1;
  EXPECT_EQ(message_of(params), "stripes.box_radius_max must be in 0..8, got 9");
  params.stripes.box_radius_max = kMaxStripeBoxRadius;
  EXPECT_EQ(message_of(params), "");
}

template <typename Params>
void expect_every_row_read_and_echoed(config::DetectorMode mode) {
  for (int row = 0; row < row_count<Params>(); ++row) {
    Params changed;
    std::string yaml, section, key;
    with_row(changed, row, [&](const ParamInfo& info, auto& field) {
      field = other_value(info, field);
      section = info.section;
      key = info.key;
      yaml = section + ":\n  " + key + ": " + yaml_value(info, field) + "\n";
    });
    config::DetectorConfig loaded;
    loaded.mode = mode;
    config::apply_yaml_config(yaml, "row.yaml", loaded);
    const Params& read = [&]() -> const Params& {
      if constexpr (std::is_same_v<Params, PaperParams>)
        return loaded.paper;
      else
        return loaded.robust;
    }();
    EXPECT_EQ(config::params_to_json(read), config::params_to_json(changed)) << yaml;
    const Params defaults{};
    EXPECT_NE(config::params_to_json(defaults)[section][key], config::params_to_json(changed)[section][key]) << yaml;
    // The printed YAML carries it, and reads back to the same parameters.
    const std::string printed = config::params_to_yaml(loaded);
    EXPECT_NE(printed.find("  " + key + ": "), std::string::npos) << printed;
    config::DetectorConfig again;
    config::apply_yaml_config(printed, "printed.yaml", again);
    EXPECT_EQ(config::params_to_json(again), config::params_to_json(loaded)) << printed;
  }
}

TEST(ParamsTable, EveryRobustRowIsReadFromYamlAndEchoed) {
  expect_every_row_read_and_echoed<RobustParams>(config::DetectorMode::robust);
}
TEST(ParamsTable, EveryPaperRowIsReadFromYamlAndEchoed) {
  expect_every_row_read_and_echoed<PaperParams>(config::DetectorMode::paper);
}

TEST(ParamsTable, TheReadmeShowsTheTablesAsTheLibraryWritesThem) {
  std::ifstream file(std::string(FIELDLINE_SOURCE_DIR) + "/README.md");
  ASSERT_TRUE(file) << "README.md";
  const std::string readme((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  for (const auto mode : {config::DetectorMode::robust, config::DetectorMode::paper}) {
    const std::string table = config::params_markdown(mode);
    EXPECT_NE(readme.find(table), std::string::npos)
        << "README.md lacks `fieldline config --markdown"
        << (mode == config::DetectorMode::paper ? " --mode paper" : "") << "` as it prints now:\n"
        << table;
  }
  config::DetectorConfig paper;
  paper.mode = config::DetectorMode::paper;
  // The example sits in a list item, indented by two spaces.
  std::string indented;
  std::istringstream lines(config::params_to_yaml(paper));
  for (std::string line; std::getline(lines, line);) indented += "  " + line + "\n";
  EXPECT_NE(readme.find(indented), std::string::npos) << "README.md's example lacks `fieldline config --mode paper`:\n"
                                                      << indented;
}

}  // namespace
}  // namespace fieldline
