// Output that means what it says, and the other long jobs on all cores (issue 12): rounding, eval's
// CSV, the detector named above each table, render -j, localize's read-ahead, their interruption.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_test_support.hpp"

namespace fieldline {
namespace {

using test::CliRun;
using test::count_lines;
namespace fs = std::filesystem;

// True when `value` is a whole number of `unit`s (as the JSON carries it, not to the last bit).
bool on_grid(double value, double unit) {
  const double steps = value / unit;
  return std::abs(steps - std::round(steps)) < 1e-6;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

std::string without_timing(const std::string& text) {
  return std::regex_replace(text, std::regex("\"timing_us\":\\{[^}]*\\}"), "");
}

class Streams : public test::CliTest {
 protected:
  void render_scene(const std::string& name) {
    ASSERT_EQ(run("render --camera " + test::camera_file() + " --size 320x240 --colour --seed 3 --random-poses --out " +
                  path(name))
                  .exit_code,
              0);
  }
  void write_suite() {
    write_text("suite.yaml", "name: tiny\nfield: msl\ncamera: " + test::camera_file() +
                                 "\nseed: 5\nscenes_per_look: 2\nlooks: [clean, sun]\nsizes: [160x100, 320x200]\n");
  }
};

TEST_F(Streams, DetectRoundsCoordinatesToHundredthsAndConfidencesToFourDigits) {
  render_scene("scene");
  const CliRun r = run("detect " + path("scene/render_0000.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  ASSERT_GT(json["segments"].size(), 2u);
  int off_hundredths = 0;  // raw doubles: almost every coordinate has more digits
  for (const auto& s : json["segments"]) {
    for (const auto& point : {s["start"], s["end"]}) {
      for (const auto& v : point) off_hundredths += !on_grid(v.get<double>(), 0.01);
    }
    off_hundredths += !on_grid(s["width"].get<double>(), 0.01);
    EXPECT_TRUE(on_grid(s["confidence"].get<double>(), 1e-4)) << s["confidence"];
  }
  for (const auto& p : json["field_boundary"]) off_hundredths += !on_grid(p[1].get<double>(), 0.01);
  EXPECT_EQ(off_hundredths, 0);
  for (const auto& [stage, us] : json["timing_us"].items()) EXPECT_TRUE(on_grid(us.get<double>(), 0.1)) << stage;
}

TEST_F(Streams, EvalScoresAreRoundedToFourDigits) {
  render_scene("scene");
  ASSERT_EQ(run("detect " + path("scene/render_0000.png") + " --json " + path("d.json")).exit_code, 0);
  const CliRun r = run("eval --truth " + path("scene/render_0000.truth.json") + " --detections " + path("d.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto score = nlohmann::json::parse(r.out);
  for (const char* key : {"precision", "recall", "f1", "fragmentation"}) {
    EXPECT_TRUE(on_grid(score[key].get<double>(), 1e-4)) << key << " " << score[key];
  }
  for (const char* key : {"endpoint_error_px", "truth_length_px", "detected_length_px"}) {
    EXPECT_TRUE(on_grid(score[key].get<double>(), 0.01)) << key << " " << score[key];
  }
  // The same score as one CSV row, under its header.
  const CliRun csv =
      run("eval --truth " + path("scene/render_0000.truth.json") + " --detections " + path("d.json") + " --format csv");
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  const auto rows = lines_of(csv.out);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], "detections,precision,recall,f1,endpoint_error_px,fragmentation,segments");
  const auto fields = csv_fields(rows[1]);
  ASSERT_EQ(fields.size(), 7u);
  EXPECT_EQ(fields[0], path("d.json"));
  EXPECT_EQ(std::stod(fields[3]), score["f1"].get<double>());
  EXPECT_EQ(std::stoi(fields[6]), score["segments"].get<int>());
}

TEST_F(Streams, SuiteCsvHasAHeaderAndOneRowPerLookAndSizeWithTheJsonNumbers) {
  write_suite();
  const CliRun csv = run("eval --suite " + path("suite.yaml") + " --format csv -j 2");
  const CliRun json = run("eval --suite " + path("suite.yaml") + " --format json -j 2");
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const auto rows = lines_of(csv.out);
  ASSERT_EQ(rows.size(), 5u) << csv.out;  // the header, then 2 looks x 2 sizes
  EXPECT_EQ(rows[0],
            "suite,detector,look,size,scenes,precision,recall,f1,endpoint_error_px,fragmentation,true_intersections,"
            "detected_intersections,intersection_precision,intersection_recall,intersection_error_px,wrong_type,"
            "true_ellipses,detected_ellipses,ellipse_precision,ellipse_recall,centre_error_px,axis_error_px");
  const auto expected = nlohmann::json::parse(json.out);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto fields = csv_fields(rows[i + 1]);
    ASSERT_EQ(fields.size(), 22u) << rows[i + 1];
    const auto& row = expected["rows"][i];
    EXPECT_EQ(fields[0], "tiny");
    EXPECT_EQ(fields[1], expected["detector"]);  // named in every row
    EXPECT_EQ(fields[2], row["look"]);
    EXPECT_EQ(fields[3], row["size"]);
    EXPECT_EQ(std::stoi(fields[4]), row["scenes"].get<int>());
    EXPECT_EQ(std::stod(fields[7]), row["f1"].get<double>());
    EXPECT_TRUE(on_grid(std::stod(fields[7]), 1e-4));
    EXPECT_EQ(std::stoi(fields[10]), row["features"]["true_intersections"].get<int>());
  }
}

TEST_F(Streams, TheSuiteTableNamesItsDetectorAbove) {
  write_suite();
  const CliRun table = run("eval --suite " + path("suite.yaml") + " -j 2");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_EQ(table.out.substr(0, table.out.find('\n')), "suite tiny, detector: fieldline robust mode (built in)");
  const CliRun paper = run("eval --suite " + path("suite.yaml") + " -j 2 --mode paper");
  EXPECT_EQ(paper.out.substr(0, paper.out.find('\n')), "suite tiny, detector: fieldline paper mode (built in)");
  EXPECT_NE(table.out.find("| look | size | scenes | precision | recall | F1 |"), std::string::npos);
}

TEST_F(Streams, LocalizationCsvIsItsSummaryRow) {
  // A hand-made result: frames 0 and 1 exactly right, frame 2 without an estimate.
  ASSERT_EQ(run("render --camera " + test::camera_file() +
                " --size 160x120 --supersampling 1 --sequence 3 --seed 2 "
                "--out " +
                path("seq"))
                .exit_code,
            0);
  const auto sequence = nlohmann::json::parse(test::slurp(dir_ / "seq" / "sequence.json"));
  std::string result;
  for (int i = 0; i < 2; ++i) {
    result += nlohmann::json{{"frame", i}, {"pose", sequence["steps"][i]["pose"]}}.dump() + "\n";
  }
  result += nlohmann::json{{"frame", 2}, {"pose", nullptr}}.dump() + "\n";
  write_text("result.ndjson", result);
  const CliRun r = run("eval --localization " + path("result.ndjson") + " --sequence " + path("seq/sequence.json") +
                       " --format csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = lines_of(r.out);
  ASSERT_EQ(rows.size(), 2u) << r.out;
  const auto header = csv_fields(rows[0]), fields = csv_fields(rows[1]);
  ASSERT_EQ(header.size(), fields.size());
  std::map<std::string, std::string> row;
  for (std::size_t i = 0; i < header.size(); ++i) row[header[i]] = fields[i];
  EXPECT_EQ(row["frames"], "3");
  EXPECT_EQ(row["estimated"], "2");
  EXPECT_EQ(row["without_estimate"], "1");
  EXPECT_EQ(row["median_position_error_m"], "0.0");
  EXPECT_EQ(row["off_share"], "0.3333");  // 1 / 3, to 4 digits
  EXPECT_EQ(row["kidnaps"], "0");
}

TEST_F(Streams, RenderOnTwoJobsWritesTheFilesOfOne) {
  const std::string args = "render --camera " + test::camera_file() +
                           " --size 160x120 --supersampling 1 --colour --random-poses --count 7 --look hard --seed 9";
  const CliRun one = run(args + " -j 1 --out " + path("one"));
  const CliRun two = run(args + " -j 2 --out " + path("two"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(count_lines(one.out), 7);
  EXPECT_EQ(std::regex_replace(two.out, std::regex("/two/"), "/one/"), one.out);  // the same lines, in order
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_ / "one")) {
    ++files;
    EXPECT_EQ(test::slurp(dir_ / "two" / entry.path().filename()), test::slurp(entry.path())) << entry.path();
  }
  EXPECT_EQ(files, 14);  // 7 images and 7 truth files
  // A sequence too, with its sequence.json.
  const std::string sequence = "render --camera " + test::camera_file() +
                               " --size 160x120 --supersampling 1 --sequence 9 --kidnap-at 4 --seed 4";
  ASSERT_EQ(run(sequence + " -j 1 --out " + path("seq1")).exit_code, 0);
  ASSERT_EQ(run(sequence + " -j 2 --out " + path("seq2")).exit_code, 0);
  EXPECT_EQ(test::slurp(dir_ / "seq2" / "sequence.json"), test::slurp(dir_ / "seq1" / "sequence.json"));
  EXPECT_EQ(test::slurp(dir_ / "seq2" / "step_0008.png"), test::slurp(dir_ / "seq1" / "step_0008.png"));
}

TEST_F(Streams, LocalizeReadsAheadOnOtherThreadsWithTheSameOutput) {
  ASSERT_EQ(run("render --camera " + test::camera_file() + " --size 320x240 --colour --sequence 16 --seed 5 --out " +
                path("seq"))
                .exit_code,
            0);
  const std::string args = "localize --sequence " + path("seq/sequence.json") + " --global";
  const CliRun one = run(args + " -j 1");
  const CliRun two = run(args + " -j 2");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(count_lines(one.out), 16);
  EXPECT_EQ(without_timing(two.out), without_timing(one.out));
}

// Starts `command` in the background, sends `signal` once `ready` (a shell test) holds, and returns
// the exit status the command ended with.
std::string interrupt_when(const std::string& command, const std::string& ready, const std::string& signal,
                           const std::string& status_file) {
  const std::string script = "( " + command + " & pid=$!; for i in $(seq 600); do " + ready +
                             " && break; sleep 0.05; done; kill -" + signal + " $pid; wait $pid; echo $? > " +
                             status_file + " )";
  EXPECT_EQ(std::system(script.c_str()), 0);
  return test::slurp(status_file);
}

TEST_F(Streams, AnInterruptedRenderLeavesCompleteFilesAndExitCode130) {
  const std::string command = std::string(FIELDLINE_EXE) + " render --camera " + test::camera_file() +
                              " --size 320x240 --colour --count 3000 -j 2 --out " + path("many") + " > " +
                              path("out.txt") + " 2> " + path("err.txt");
  const std::string status = interrupt_when(command, "[ -s " + path("out.txt") + " ]", "INT", path("status.txt"));
  EXPECT_EQ(status, "130\n") << test::slurp(dir_ / "err.txt");
  const int lines = count_lines(test::slurp(dir_ / "out.txt"));
  EXPECT_GT(lines, 0);
  EXPECT_LT(lines, 3000);
  EXPECT_EQ(test::slurp(dir_ / "err.txt"),
            "fieldline: interrupted after " + std::to_string(lines) + " of 3000 images; those are complete\n");
  // Every file listed is whole (written under a temporary name, then renamed), and no temporary is left.
  int pngs = 0;
  for (const auto& entry : fs::directory_iterator(dir_ / "many")) {
    EXPECT_NE(entry.path().extension(), ".partial") << entry.path();
    pngs += entry.path().extension() == ".png";
  }
  EXPECT_EQ(pngs, lines);
}

TEST_F(Streams, AnInterruptedLocalizationHasWholeLinesAndExitCode130) {
  ASSERT_EQ(run("render --camera " + test::camera_file() +
                " --size 160x120 --supersampling 1 --sequence 3 --seed 5 "
                "--out " +
                path("seq"))
                .exit_code,
            0);
  // A long sequence from the three frames: the same images over and over (the tracker does not mind).
  auto sequence = nlohmann::json::parse(test::slurp(dir_ / "seq" / "sequence.json"));
  nlohmann::json steps = nlohmann::json::array();
  for (int i = 0; i < 20000; ++i) {
    nlohmann::json step = sequence["steps"][i % 3];
    step["frame"] = i;
    step["time"] = i / 30.0;
    steps.push_back(step);
  }
  sequence["steps"] = steps;
  sequence.erase("kidnap_frames");
  write_text("seq/long.json", sequence.dump());
  const std::string command = std::string(FIELDLINE_EXE) + " localize --sequence " + path("seq/long.json") +
                              " --global -j 2 --json " + path("out.ndjson") + " 2> " + path("err.txt");
  const std::string status = interrupt_when(command, "[ -s " + path("out.ndjson") + " ]", "TERM", path("status.txt"));
  EXPECT_EQ(status, "130\n") << test::slurp(dir_ / "err.txt");
  const std::string written = test::slurp(dir_ / "out.ndjson");
  const int lines = count_lines(written);
  EXPECT_GT(lines, 0);
  EXPECT_LT(lines, 20000);
  EXPECT_EQ(written.back(), '\n');
  for (const std::string& line : lines_of(written)) EXPECT_TRUE(nlohmann::json::accept(line)) << line;
  EXPECT_EQ(test::slurp(dir_ / "err.txt"), "fieldline: interrupted after " + std::to_string(lines) +
                                               " of 20000 frames; the output holds those (no trajectory plot)\n");
}

}  // namespace
}  // namespace fieldline
