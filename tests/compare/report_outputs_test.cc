// End to end, issue 20: what a script and a paper take from `stereobench compare`: metrics.json
// in every run folder (the figures `eval` prints), results.csv (tidy rows equal to the tables),
// plots in the --plot-format asked for, and report.html opened in headless Chromium (no script
// error, every image decoded, every WebGL view drawn, a screenshot kept).
#include "stereobench/host/trajectory_io.h"
#include "tests/common/run_command.h"
#include "tests/compare/compare_support.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Result = ::stereobench::test::CommandResult;
using compare_test::BuildDir;
using compare_test::Count;
using compare_test::CsvTable;
using compare_test::kSeq1;
using compare_test::kSeq2;
using compare_test::Slurp;
using compare_test::SplitCsv;
using compare_test::Stereobench;

// One sweep for every check here (one TEST: ctest runs each TEST in its own process, and two
// sweeps into one folder at once would be refused): 2 variants x 2 sequences x 2 repeats, PDF
// plots, renders, and a variant whose runs fail.
std::string g_dir;
std::string Out() { return g_dir + "/out"; }

Result Sweep() {
  g_dir = BuildDir() + "/tests/compare_out/report_outputs";
  fs::remove_all(g_dir);
  fs::create_directories(g_dir);
  std::ofstream(g_dir + "/e.yaml") << "name: outputs\n"
                                   << "sequences:\n"
                                   << "  - { spec: \"" << kSeq1 << "\", label: s1 }\n"
                                   << "  - { spec: \"" << kSeq2 << "\", label: s2 }\n"
                                   << "variants:\n"
                                   << "  - " SB_SOURCE_DIR "/pipelines/encoder-only.yaml\n"
                                   << "  - " SB_SOURCE_DIR "/pipelines/first-slice.yaml\n"
                                   // Fails at frame 3: four failed runs, for the notes' order.
                                   << "  - " COMPARE_FIXTURE_DIR "/throw.yaml\n"
                                   << "tables: [ ate, rpe, feature_counts ]\n"
                                   << "repeats: 2\n"
                                   << "render: true\n";
  return Stereobench("compare " + g_dir + "/e.yaml --out " + Out() +
                     " --jobs 2 --plot-format pdf --plugin-path " COMPARE_TEST_PLUGIN_DIR);
}

// The notes come in sequence order: the odometry notes (they came in the order of their text,
// s2 before s1), then the failed runs in (sequence, variant, repeat) order, not in the order the
// runs finished in (two at a time).
void NotesAreSortedBySequence() {
  const std::string md = Slurp(Out() + "/report.md");
  size_t last = 0;
  for (const char* note :
       {"Odometry of s1: ", "Odometry of s2: ", "Failed run: throw on s1 (repeat 1)",
        "Failed run: throw on s1 (repeat 2)", "Failed run: throw on s2 (repeat 1)",
        "Failed run: throw on s2 (repeat 2)"}) {
    const size_t at = md.find(note);
    ASSERT_NE(at, std::string::npos) << note << "\n" << md;
    EXPECT_GT(at, last) << note;
    last = at;
  }
}

void ExpectSame(const json& ours, const json& eval, const std::string& what) {
  if (eval.is_null()) {
    EXPECT_TRUE(ours.is_null()) << what;
    return;
  }
  ASSERT_TRUE(ours.is_number()) << what << ": " << ours;
  const double a = ours.get<double>(), b = eval.get<double>();
  // eval --json prints 9 significant digits.
  EXPECT_NEAR(a, b, 1e-8 * std::max(1.0, std::fabs(b))) << what;
}

void MetricsJsonHoldsWhatEvalPrintsAndTheCountsAndTimings() {
  const std::string run = Out() + "/runs/first-slice/s2/rep-2";
  const json m = json::parse(Slurp(run + "/metrics.json"));
  const Result eval =
      Stereobench("eval --gt " + run + "/groundtruth.tum --est " + run + "/trajectory.tum --json");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const json e = json::parse(eval.output);
  const json& ev = m.at("evaluation");
  EXPECT_EQ(ev.at("ate").at("matched"), e.at("association").at("matched"));
  for (const char* metric : {"ate", "rpe"}) {
    for (const char* part : {"translation_m", "rotation_deg"}) {
      for (const char* stat : {"rmse", "mean", "median", "std", "min", "max", "count"}) {
        ExpectSame(ev.at(metric).at(part).at(stat), e.at(metric).at(part).at(stat),
                   std::string(metric) + "." + part + "." + stat);
      }
    }
  }
  EXPECT_EQ(ev.at("rpe").at("pairs"), e.at("rpe").at("pairs"));
  for (const char* k : {"segments", "path_length_m", "t_err_percent", "r_err_deg_per_100m"}) {
    ExpectSame(ev.at("kitti").at(k), e.at("kitti").at(k), std::string("kitti.") + k);
  }
  // The per-axis table on the robot-frame files, as the command recorded in the file says.
  EXPECT_EQ(ev.at("paper_axis").at("command"),
            "stereobench eval --gt groundtruth_robot.tum --est trajectory_robot.tum "
            "--body-frame robot");
  const Result axis = Stereobench("eval --gt " + run + "/groundtruth_robot.tum --est " + run +
                                  "/trajectory_robot.tum --body-frame robot --json");
  ASSERT_EQ(axis.exit_code, 0) << axis.output;
  const json a = json::parse(axis.output).at("paper_axis");
  for (const char* ax : {"x", "y"}) {
    for (const char* stat : {"average_mm", "max_abs_mm", "rmse_mm", "std_mm", "count"}) {
      ExpectSame(ev.at("paper_axis").at(ax).at(stat), a.at(ax).at(stat),
                 std::string("paper_axis.") + ax + "." + stat);
    }
  }
  // Counts and timings are frames.csv's.
  const std::vector<double> matched = ReadCsvColumn(run + "/frames.csv", "matched");
  const std::vector<double> total_ms = ReadCsvColumn(run + "/frames.csv", "total_ms");
  double sum = 0, ms = 0;
  for (double v : matched) sum += v;
  for (double v : total_ms) ms += v;
  ASSERT_FALSE(matched.empty());
  EXPECT_GT(sum, 0);
  EXPECT_DOUBLE_EQ(m.at("counts").at("matched").at("total").get<double>(), sum);
  EXPECT_NEAR(m.at("timings_ms").at("total").at("mean").get<double>(), ms / total_ms.size(), 1e-9);
  EXPECT_EQ(m.at("frames").get<size_t>(), matched.size());
  for (const char* stage : {"decode", "detect", "track", "stereo", "estimate", "fusion"}) {
    EXPECT_TRUE(m.at("timings_ms").contains(stage)) << stage;
  }
  // Listed in the manifest, which is written after it (a rerun's cleanup removes it).
  const std::string manifest = Slurp(run + "/manifest.yaml");
  EXPECT_NE(manifest.find("metrics.json"), std::string::npos);
  EXPECT_GE(fs::last_write_time(run + "/manifest.yaml"),
            fs::last_write_time(run + "/metrics.json"));
  // A run without stereo has counts too, and every run folder has the file.
  for (const char* v : {"encoder-only", "first-slice"}) {
    for (const char* s : {"s1", "s2"}) {
      for (const char* rep : {"rep-1", "rep-2"}) {
        EXPECT_TRUE(
            fs::is_regular_file(Out() + "/runs/" + v + "/" + s + "/" + rep + "/metrics.json"))
            << v << " " << s << " " << rep;
      }
    }
  }
}

void ResultsCsvIsTidyAndEqualsTheTables() {
  std::stringstream in(Slurp(Out() + "/results.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "variant,sequence,repeat,metric,value,unit");
  // (variant, sequence, metric) -> value per repeat.
  std::map<std::string, std::map<int, double>> values;
  std::set<std::string> keys;
  size_t rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = SplitCsv(line);
    ASSERT_EQ(f.size(), 6u) << line;
    const std::string key = f[0] + "|" + f[1] + "|" + f[2] + "|" + f[3];
    EXPECT_TRUE(keys.insert(key).second) << "duplicate row " << key;
    EXPECT_FALSE(f[5].empty()) << line;
    if (f[4].empty()) continue;  // not computable (e.g. no KITTI segment fits)
    char* end = nullptr;
    const double v = std::strtod(f[4].c_str(), &end);
    ASSERT_EQ(*end, '\0') << line;
    values[f[0] + "|" + f[1] + "|" + f[3]][std::stoi(f[2])] = v;
    ++rows;
  }
  EXPECT_GT(rows, 200u);
  const std::string csv = Slurp(Out() + "/tables.csv");
  // mean (std) over the two repeats, as the tables print them.
  const auto cell = [&](const std::string& key, int precision) {
    const std::map<int, double>& r = values.at(key);
    EXPECT_EQ(r.size(), 2u) << key;
    const double mean = (r.at(1) + r.at(2)) / 2, sd = std::fabs(r.at(1) - r.at(2)) / 2;
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*f (%.*f)", precision, mean, precision, sd);
    return std::string(buf);
  };
  size_t compared = 0;
  for (const auto& row : CsvTable(csv, "Absolute trajectory error")) {
    if (row.size() < 3 || (row[0] != "s1" && row[0] != "s2")) continue;
    if (row[1] == "throw") {  // no results, no rows
      EXPECT_EQ(row[2], "failed");
      EXPECT_EQ(values.count("throw|" + row[0] + "|ate.translation_m.rmse"), 0u);
      continue;
    }
    const std::string key = row[1] + "|" + row[0] + "|";
    EXPECT_EQ(row[2], cell(key + "ate.translation_m.rmse", 4)) << row[1] << " " << row[0];
    EXPECT_EQ(row[3], cell(key + "ate.translation_m.mean", 4));
    ++compared;
  }
  for (const auto& row : CsvTable(csv, "Relative pose error over 1 frame")) {
    if (row.size() < 3 || (row[0] != "s1" && row[0] != "s2") || row[1] == "throw") continue;
    EXPECT_EQ(row[2], cell(row[1] + "|" + row[0] + "|rpe.translation_m.rmse", 4));
    ++compared;
  }
  const auto counts = CsvTable(csv, "Stereo-matched features (Kim et al., Table 2 layout)");
  for (const auto& row : counts) {
    if (row.size() < 3 || (row[0] != "s1" && row[0] != "s2")) continue;
    EXPECT_EQ(row[2], cell("first-slice|" + row[0] + "|counts.matched.total", 0));
    ++compared;
  }
  EXPECT_EQ(compared, 4u + 4u + 2u);
  EXPECT_EQ(values.at("first-slice|s1|ate.translation_m.rmse").size(), 2u);
}

void PlotsComeInTheAskedFormatAndThePageEmbedsPng() {
  size_t pdfs = 0;
  for (const auto& entry : fs::directory_iterator(Out() + "/plots")) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(entry.path().extension(), ".pdf") << name;
    EXPECT_EQ(Slurp(entry.path().string()).compare(0, 5, "%PDF-"), 0) << name;
    ++pdfs;
  }
  // Per sequence: trajectories, 2 coloured by error, errors, matched; then 2 box plots and the
  // stacked time bars.
  EXPECT_EQ(pdfs, 2u * 5u + 3u);
  for (const char* f : {"plots/box-ate.pdf", "plots/trajectory-error-first-slice-s2.pdf",
                        "plots/time-per-stage.pdf"}) {
    EXPECT_TRUE(fs::is_regular_file(Out() + "/" + f)) << f;
  }
  const std::string md = Slurp(Out() + "/report.md");
  EXPECT_NE(md.find("(plots/errors-s1.pdf)"), std::string::npos);
  // figures.tex includes every PDF, for a paper beside tables.tex.
  const std::string fig = Slurp(Out() + "/figures.tex");
  EXPECT_EQ(Count(fig, "\\includegraphics[width=\\linewidth]{plots/"), pdfs);
  EXPECT_NE(fig.find("{plots/box-ate.pdf}"), std::string::npos);
  const std::string html = Slurp(Out() + "/report.html");
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);  // one self-contained file
  EXPECT_NE(html.find("<canvas id=\"sb-cloud-0\""), std::string::npos);
  EXPECT_NE(html.find("<canvas id=\"sb-cloud-1\""), std::string::npos);
}

// The chromium binary, or "".
std::string Chromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const Result r = ::stereobench::test::RunCommand(std::string("command -v ") + name);
    if (r.exit_code == 0 && !r.output.empty()) return r.output.substr(0, r.output.find('\n'));
  }
  return "";
}

void HtmlReportRendersInHeadlessChromium() {
  const std::string chromium = Chromium();
  if (chromium.empty()) {
    const char* require = std::getenv("STEREOBENCH_REQUIRE_BROWSER");
    if (require != nullptr && std::string(require) == "1") {
      FAIL() << "STEREOBENCH_REQUIRE_BROWSER=1 but no chromium on PATH (Debian: apt-get install "
                "chromium)";
    }
    GTEST_SKIP() << "chromium is not installed: report.html is not checked in a browser "
                    "(Debian: apt-get install chromium; CI sets STEREOBENCH_REQUIRE_BROWSER=1)";
  }
  const std::string html = Out() + "/report.html";
  const std::string shot = g_dir + "/report-screenshot.png";
  const std::string log = g_dir + "/chromium.log";
  fs::remove(shot);
  // Root needs --no-sandbox; WebGL without a GPU through ANGLE's SwiftShader.
  const Result r = ::stereobench::test::RunCommand(
      "timeout 120 " + chromium +
      " --headless --no-sandbox --use-gl=angle --use-angle=swiftshader "
      "--enable-unsafe-swiftshader --no-first-run --user-data-dir=" +
      g_dir +
      "/chromium-profile --enable-logging=stderr --v=0 --virtual-time-budget=10000 "
      "--window-size=1200,3000 --screenshot=" +
      shot + " file://" + html + " > " + log + " 2>&1");
  const std::string out = Slurp(log);
  ASSERT_EQ(r.exit_code, 0) << out;
  // The page's own status line, logged to the console once everything has loaded.
  const std::string page = Slurp(html);
  const std::string expected = "report-status: ok images=" + std::to_string(Count(page, "<img ")) +
                               " viewers=" + std::to_string(Count(page, "<canvas "));
  EXPECT_NE(out.find(expected), std::string::npos) << "expected '" << expected << "' in\n" << out;
  EXPECT_EQ(out.find("report-status: FAILED"), std::string::npos) << out;
  EXPECT_EQ(out.find("Uncaught"), std::string::npos) << out;
  // The 13 plots, and a render per (variant, sequence) when the viewer is built.
  const bool viewer = fs::exists(BuildDir() + "/bin/stereobench-viewer");
  EXPECT_EQ(Count(page, "<img "), viewer ? 13u + 4u : 13u);
  // The screenshot is kept beside the report: the page drew something.
  const cv::Mat image = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << shot << "\n" << out;
  EXPECT_EQ(image.cols, 1200);
  cv::Scalar mean, sd;
  cv::meanStdDev(image, mean, sd);
  EXPECT_GT(sd[0], 10.0);
}

TEST(ReportOutputs, UnknownPlotFormatIsAUsageError) {
  const Result r = Stereobench("compare e.yaml --out /nonexistent --plot-format jpeg");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--plot-format: plot format 'jpeg': expected png, svg or pdf"),
            std::string::npos)
      << r.output;
}

TEST(ReportOutputs, MetricsJsonResultsCsvPlotFormatAndTheReportInABrowser) {
  const Result sweep = Sweep();
  ASSERT_EQ(sweep.exit_code, 1) << sweep.output;  // the throw variant's runs failed
  ASSERT_NE(sweep.output.find("runs       8 ok, 0 skipped, 4 failed"), std::string::npos)
      << sweep.output;
  {
    SCOPED_TRACE("notes");
    NotesAreSortedBySequence();
  }
  {
    SCOPED_TRACE("metrics.json");
    MetricsJsonHoldsWhatEvalPrintsAndTheCountsAndTimings();
  }
  {
    SCOPED_TRACE("results.csv");
    ResultsCsvIsTidyAndEqualsTheTables();
  }
  {
    SCOPED_TRACE("plots");
    PlotsComeInTheAskedFormatAndThePageEmbedsPng();
  }
  SCOPED_TRACE("browser");
  HtmlReportRendersInHeadlessChromium();  // last: it skips where there is no chromium
}

}  // namespace
}  // namespace stereobench
