// The README shows the programs in examples/ verbatim, so that what a newcomer copies is what the
// tests build and run (tests/examples/run_*.sh).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace {

std::string read(const std::filesystem::path& path) {
  std::ifstream file(path);
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

TEST(ReadmeExamples, EveryExampleProgramIsInTheReadmeVerbatim) {
  const std::filesystem::path source = FIELDLINE_SOURCE_DIR;
  const std::string readme = read(source / "README.md");
  ASSERT_FALSE(readme.empty());
  int examples = 0;
  for (const auto& entry : std::filesystem::directory_iterator(source / "examples")) {
    if (entry.path().extension() != ".cpp") continue;
    ++examples;
    const std::string code = read(entry.path());
    EXPECT_NE(readme.find("```cpp\n" + code + "```\n"), std::string::npos)
        << entry.path().filename() << " is not in README.md as it is in examples/";
  }
  EXPECT_GE(examples, 1);
}

}  // namespace
