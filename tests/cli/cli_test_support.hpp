#pragma once
// Running the fieldline command from a test: a private folder per test, the command's exit code
// and output, and the one-line-error check every refusal must pass. FIELDLINE_EXE and
// FIELDLINE_DATA_DIR come from the test's CMake target.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fieldline::test {

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
  double seconds = 0;
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

inline int count_lines(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return lines;
}

inline std::string camera_file() { return std::string(FIELDLINE_DATA_DIR) + "/cameras/msl_front.yaml"; }

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // The process id too: several checkouts may run their suites at once on one machine.
    dir_ = std::filesystem::temp_directory_path() / (std::string("fieldline_cli_") + std::to_string(::getpid()) + "_" +
                                                     info->test_suite_name() + "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  void write_bytes(const std::string& name, const std::vector<std::uint8_t>& bytes) const {
    std::ofstream(dir_ / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  void write_text(const std::string& name, const std::string& text) const { std::ofstream(dir_ / name) << text; }

  // Runs the command under `timeout`, so that a hang fails the test (exit 124) instead of the run.
  // The command finishes its current input on SIGTERM (clean interruption), so a call blocked in
  // the kernel would outlive it: SIGKILL follows 5 s later.
  CliRun run(const std::string& arguments, int timeout_seconds = 300) const {
    const std::filesystem::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string command = "timeout -k 5 " + std::to_string(timeout_seconds) + " " + std::string(FIELDLINE_EXE) +
                                " " + arguments + " > " + out.string() + " 2> " + err.string() + " < /dev/null";
    const auto start = std::chrono::steady_clock::now();
    const int status = std::system(command.c_str());
    CliRun result;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.out = slurp(out);
    result.err = slurp(err);
    return result;
  }

  // A bad input gives exit `code`, exactly one stderr line naming `what`, and no stdout.
  void expect_one_line_error(const std::string& arguments, int code, const std::string& what) const {
    const CliRun r = run(arguments);
    EXPECT_EQ(r.exit_code, code) << arguments << "\n" << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << arguments << "\n" << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << arguments << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << arguments << "\n" << r.out;
  }

  std::filesystem::path dir_;
};

}  // namespace fieldline::test
