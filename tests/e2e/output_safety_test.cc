// End-to-end: what `stereobench run` and `live` write, and where (issue #21), through the real
// program. Nothing a user keeps is written over: an output folder that is the input, holds it or
// lies inside it is refused, as is one holding files that are not a run's. A rerun leaves nothing
// of the previous run beside its own files. A file that cannot be written, the map included,
// fails the run with one message naming it, and no file that looks whole is left. The manifest
// comes last, after the map, so that a folder with a manifest is a complete run.
#include "stereobench/host/trajectory_io.h"
#include "tests/e2e/e2e_support.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <unistd.h>
#include <vector>

namespace stereobench {
namespace {

namespace fs = std::filesystem;

using e2e::Result;
using e2e::Shell;
using e2e::Stereobench;

// A fresh, missing folder under the build tree.
std::string OutDir(const std::string& name) { return e2e::FreshOutDir("safety/" + name); }

// The whole file; empty when it cannot be read.
std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string WriteFile(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// The names in `dir`, sorted.
std::vector<std::string> Names(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

// No temporary ("<name>.tmp.<pid>") in `dir`.
void ExpectNoTemporary(const std::string& dir) {
  for (const std::string& name : Names(dir)) {
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << dir << "/" << name;
  }
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

bool ViewerBuilt() { return fs::exists(SB_BINARY_DIR "/bin/stereobench-viewer"); }

// 5 frames of the straight run at 320x240: about 0.2 m, a map of a few hundred points.
constexpr const char* kDataset = "'synthetic:straight?seed=1&frames=5&width=320&height=240'";

// `stereobench run pipelines/PIPELINE.yaml --dataset DATASET --out OUT --quiet EXTRA`.
Result RunInto(const std::string& pipeline, const std::string& dataset, const std::string& out,
               const std::string& extra = "") {
  return Stereobench("run pipelines/" + pipeline + ".yaml --dataset " + dataset + " --out " + out +
                     " --quiet" + extra);
}

// The same sequence as a native dataset folder (`stereobench dataset synth`).
std::string NativeDataset(const std::string& dir) {
  const Result r = Stereobench(
      "dataset synth --scenario straight --seed 1 --frames 5 --width 320 "
      "--height 240 --out " +
      dir);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return dir;
}

// Item 1: `run --dataset native:D --out D` replaced the dataset's frames.csv with the run's.
TEST(OutputSafety, OutFolderThatIsHoldsOrLiesInsideTheInputIsRefused) {
  const std::string dir = OutDir("input");
  const std::string data = NativeDataset(dir + "/D");
  const std::string frames = ReadFile(data + "/frames.csv");
  ASSERT_FALSE(frames.empty());
  const std::vector<std::string> before = Names(data);
  fs::create_directory_symlink(data, dir + "/link");

  // The folder itself (also spelled differently, and through a link), a folder inside it, and
  // the folder around it.
  for (const std::string& out :
       {data, data + "/", data + "/../D", dir + "/link", data + "/run", dir}) {
    const Result r = RunInto("encoder-only", "native:" + data, out);
    EXPECT_EQ(r.exit_code, 2) << out << "\n" << r.output;
    EXPECT_NE(r.output.find("--out " + out), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("the folder of --dataset native:" + data), std::string::npos)
        << r.output;
  }
  // A bare folder is read as native:DIR.
  EXPECT_EQ(RunInto("encoder-only", data, data).exit_code, 2);
  EXPECT_EQ(ReadFile(data + "/frames.csv"), frames);
  EXPECT_EQ(Names(data), before);

  // live: the run folder is not the recording, nor the folder of the camera's images; both are
  // refused before the camera is opened.
  const std::string live = "live pipelines/encoder-only.yaml --camera left=" + data +
                           "/left/%06d.png,right=" + data + "/right/%06d.png --quiet";
  const Result record = Stereobench(live + " --record " + dir + "/rec --out " + dir + "/rec");
  EXPECT_EQ(record.exit_code, 2) << record.output;
  EXPECT_NE(record.output.find("--out " + dir + "/rec is the folder of --record " + dir + "/rec"),
            std::string::npos)
      << record.output;
  const Result camera = Stereobench(live + " --out " + data);
  EXPECT_EQ(camera.exit_code, 2) << camera.output;
  EXPECT_NE(camera.output.find("--out " + data + " contains the folder of --camera left=" + data),
            std::string::npos)
      << camera.output;
  EXPECT_EQ(ReadFile(data + "/frames.csv"), frames);
  EXPECT_EQ(Names(data), before);

  // Beside the dataset is fine.
  const Result ok = RunInto("encoder-only", "native:" + data, dir + "/run");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

// Item 2: PCL's PLY writer does not report a short write, so a full disk during the map export
// left a cut map.ply under its final name, and `run` ignored the export's failure (exit 0). A full
// disk is simulated with the file-size limit (ulimit -f, SIGXFSZ ignored: a write past it fails
// with EFBIG as one on a full disk fails with ENOSPC). map_points.csv is twice the size of map.ply
// (text against binary: 33 KB against 15 KB for 972 points), so one limit for the whole run fails
// map_points.csv first; the limit is put on the export alone, through a copy of the program
// whose stereobench-viewer (found beside the program) is a script that sets it. `ulimit -f 2` in
// /bin/sh (dash: 512-byte blocks) is 1 KiB: PCL's header gets through, the points do not
// (map.ply is about 6 KB here).
TEST(OutputSafety, MapThatCannotBeWrittenFailsTheRunAndLeavesNoMapOrManifest) {
  if (!ViewerBuilt()) GTEST_SKIP() << "the viewer is not built: run exports no map";
  const std::string dir = OutDir("full-disk-map");
  fs::create_directories(dir + "/bin");
  fs::create_directories(dir + "/lib/stereobench");
  std::error_code ec;
  fs::create_hard_link(SB_BINARY_DIR "/bin/stereobench", dir + "/bin/stereobench", ec);
  if (ec) fs::copy_file(SB_BINARY_DIR "/bin/stereobench", dir + "/bin/stereobench");
  fs::create_directory_symlink(SB_BINARY_DIR "/lib/stereobench/plugins",
                               dir + "/lib/stereobench/plugins");
  WriteFile(dir + "/bin/stereobench-viewer",
            "#!/bin/sh\ntrap '' XFSZ\nulimit -f 2\nexec " SB_BINARY_DIR
            "/bin/stereobench-viewer \"$@\"\n");
  fs::permissions(dir + "/bin/stereobench-viewer", fs::perms::owner_all);

  const std::string out = dir + "/run";
  const Result r = Shell(dir + "/bin/stereobench run pipelines/first-slice.yaml --dataset " +
                         kDataset + " --out " + out + " --quiet");
  EXPECT_EQ(r.exit_code, 5) << r.output;
  // "stereobench run: OUT/map.ply: cannot write PLY: File too large", once.
  EXPECT_EQ(
      Count(r.output, "stereobench run: " + out + "/map.ply: cannot write PLY: File too large"), 1u)
      << r.output;
  EXPECT_EQ(Count(r.output, "File too large"), 1u) << r.output;
  EXPECT_FALSE(fs::exists(out + "/map.ply"));
  EXPECT_FALSE(fs::exists(out + "/map.pcd"));
  // No manifest: the folder does not read as a complete run.
  EXPECT_FALSE(fs::exists(out + "/manifest.yaml"));
  ExpectNoTemporary(out);
  // What was written before the export is whole.
  EXPECT_EQ(ReadTrajectory(out + "/trajectory.tum").size(), 5u);

  // The export on its own (`stereobench export`, the viewer) fails the same way.
  const std::string complete = dir + "/complete";
  ASSERT_EQ(RunInto("first-slice", kDataset, complete).exit_code, 0);
  const Result e = Shell("trap '' XFSZ; ulimit -f 2; " SB_BINARY_DIR "/bin/stereobench export " +
                         complete + " --out-dir " + dir + "/export");
  EXPECT_EQ(e.exit_code, 5) << e.output;
  EXPECT_NE(e.output.find(dir + "/export/map.ply: cannot write PLY: File too large"),
            std::string::npos)
      << e.output;
  EXPECT_FALSE(fs::exists(dir + "/export/map.ply"));
  ExpectNoTemporary(dir + "/export");
}

// Item 3: a rerun into a run folder kept the files the new run does not write (a run without
// ground truth after one with it kept groundtruth.tum, and eval then compared against the other
// run's data), and stale temporaries. The previous run's files go, the user's stay.
TEST(OutputSafety, RerunRemovesEveryFileOfThePreviousRunAndNothingElse) {
  const std::string dir = OutDir("rerun");
  const std::string out = dir + "/run";
  ASSERT_EQ(RunInto("first-slice", kDataset, out).exit_code, 0);
  ASSERT_TRUE(fs::exists(out + "/groundtruth.tum"));
  WriteFile(out + "/notes.txt", "mine\n");
  WriteFile(out + "/trajectory.tum.tmp.999999", "half a trajectory");  // a killed writer's
  WriteFile(out + "/manifest.yaml.tmp.999999", "half a manifest");
  // The same sequence without ground truth.
  const std::string data = NativeDataset(dir + "/no-gt");
  fs::remove(data + "/groundtruth.csv");

  const Result r = RunInto("encoder-only", "native:" + data, out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(Names(out), (std::vector<std::string>{"frames.csv", "manifest.yaml", "map_points.csv",
                                                  "metrics.json", "notes.txt", "trajectory.kitti",
                                                  "trajectory.tum", "trajectory_robot.tum"}));
  EXPECT_EQ(ReadFile(out + "/notes.txt"), "mine\n");
  const YAML::Node m = YAML::LoadFile(out + "/manifest.yaml");
  EXPECT_EQ(m["pipeline"]["name"].as<std::string>(), "encoder-only");
  EXPECT_FALSE(m["dataset"]["has_groundtruth"].as<bool>());
  EXPECT_EQ(ReadTrajectory(out + "/trajectory.tum").size(), 5u);
}

// Item 3: a rerun killed while it writes its files left the previous run's manifest beside the
// new run's trajectories (a folder that reads as complete, with two runs in it). A write that
// fails halfway through the files stops the run where a kill would: the file-size limit of 2 KiB
// (`ulimit -f 4` in /bin/sh, dash's 512-byte blocks) lets every file of this run through but the
// last two, metrics.json (about 4 KB, written just before the manifest) and the manifest (4.4 KB;
// frames.csv, the next largest, is 1 KB): the write of metrics.json fails. The folder then holds
// no manifest, and nothing of the previous run.
TEST(OutputSafety, RerunStoppedWhileWritingLeavesNoManifestOfThePreviousRun) {
  const std::string dir = OutDir("rerun-stopped");
  const std::string out = dir + "/run";
  ASSERT_EQ(RunInto("first-slice", kDataset, out).exit_code, 0);  // also caches the sequence
  const Result r = Shell("trap '' XFSZ; ulimit -f 4; " SB_BINARY_DIR
                         "/bin/stereobench run "
                         "pipelines/encoder-only.yaml --dataset " +
                         std::string(kDataset) + " --out " + out + " --quiet");
  EXPECT_EQ(r.exit_code, 5) << r.output;
  EXPECT_NE(r.output.find(out + "/metrics.json: cannot write: File too large"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out + "/manifest.yaml"));
  EXPECT_FALSE(fs::exists(out + "/map.ply"));  // first-slice's map
  ExpectNoTemporary(out);
  // The trajectory there is the new run's.
  const std::string reference = dir + "/reference";
  ASSERT_EQ(RunInto("encoder-only", kDataset, reference).exit_code, 0);
  EXPECT_EQ(ReadFile(out + "/trajectory.tum"), ReadFile(reference + "/trajectory.tum"));
}

// Item 5: map.ply and map.pcd were exported after the manifest, so a run killed between the two
// read as complete without its map. The manifest now comes after them and lists them.
TEST(OutputSafety, ManifestIsWrittenAfterTheMapAndListsIt) {
  if (!ViewerBuilt()) GTEST_SKIP() << "the viewer is not built: run exports no map";
  const std::string out = OutDir("manifest-last");
  const Result r = RunInto("first-slice", kDataset, out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(out + "/map.ply"));
  ASSERT_TRUE(fs::exists(out + "/map.pcd"));
  const auto manifest_time = fs::last_write_time(out + "/manifest.yaml");
  for (const char* file : {"map.ply", "map.pcd", "trajectory.tum", "map_points.csv"}) {
    EXPECT_GE(manifest_time, fs::last_write_time(out + "/" + file)) << file;
  }
  const YAML::Node m = YAML::LoadFile(out + "/manifest.yaml");
  std::vector<std::string> files;
  for (const YAML::Node& f : m["result"]["files"]) files.push_back(f.as<std::string>());
  for (const char* file : {"map.ply", "map.pcd"}) {
    EXPECT_NE(std::find(files.begin(), files.end(), file), files.end()) << file;
    EXPECT_TRUE(m["result"]["file_frames"][file].IsDefined()) << file;
  }
  // Every file the manifest lists is there.
  for (const std::string& f : files) EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
}

// Item 6: `--out` into a folder holding a user's files (their frames.csv beside their thesis)
// wrote over them without a word; `live --record` looked for frames.csv only.
TEST(OutputSafety, OutFolderWithOtherFilesIsRefusedUnlessForced) {
  const std::string dir = OutDir("foreign");
  const std::string user = dir + "/thesis";
  WriteFile(user + "/thesis.tex", "\\chapter{Results}\n");
  WriteFile(user + "/frames.csv", "my,own,data\n");

  const Result r = RunInto("encoder-only", kDataset, user);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--out " + user +
                          ": not empty and not a run folder: it holds "
                          "'thesis.tex'"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
  EXPECT_EQ(ReadFile(user + "/frames.csv"), "my,own,data\n");
  EXPECT_EQ(Names(user), (std::vector<std::string>{"frames.csv", "thesis.tex"}));

  // live: the same for --out, and a recording starts in an empty folder.
  const std::string live =
      "live pipelines/encoder-only.yaml --camera left=/nonexistent/l.png,"
      "right=/nonexistent/r.png --quiet";
  const Result live_out = Stereobench(live + " --out " + user);
  EXPECT_EQ(live_out.exit_code, 2) << live_out.output;
  EXPECT_NE(live_out.output.find("it holds 'thesis.tex'"), std::string::npos) << live_out.output;
  const Result live_record =
      Stereobench(live + " --record " + user + " --out " + dir + "/live-run");
  EXPECT_EQ(live_record.exit_code, 2) << live_record.output;
  EXPECT_NE(live_record.output.find("--record " + user + ": not empty: it holds 'frames.csv'"),
            std::string::npos)
      << live_record.output;
  EXPECT_EQ(ReadFile(user + "/frames.csv"), "my,own,data\n");
  EXPECT_FALSE(fs::exists(dir + "/live-run"));

  // --force writes the run's files and leaves the others.
  const Result forced = RunInto("encoder-only", kDataset, user, " --force");
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_TRUE(fs::exists(user + "/manifest.yaml"));
  EXPECT_EQ(ReadFile(user + "/thesis.tex"), "\\chapter{Results}\n");

  // A folder holding only a run's files (what a killed run leaves) is a run folder, and so is
  // one holding the pipeline file beside them.
  const std::string killed = dir + "/killed";
  WriteFile(killed + "/trajectory.tum", "");
  WriteFile(killed + "/frames.csv.tmp.999999", "");
  const Result again = RunInto("encoder-only", kDataset, killed);
  EXPECT_EQ(again.exit_code, 0) << again.output;
  ExpectNoTemporary(killed);
  const std::string own = dir + "/own";
  fs::create_directories(own);
  fs::copy_file(SB_SOURCE_DIR "/pipelines/encoder-only.yaml", own + "/p.yaml");
  const Result with_pipeline =
      Stereobench("run " + own + "/p.yaml --dataset " + kDataset + " --out " + own + " --quiet");
  EXPECT_EQ(with_pipeline.exit_code, 0) << with_pipeline.output;
}

}  // namespace
}  // namespace stereobench

namespace stereobench {
namespace {

// frames.csv without its timing columns (those from decode_ms on), line by line.
std::string WithoutTimings(const std::string& csv) {
  std::string out;
  size_t start = 0;
  while (start < csv.size()) {
    size_t end = csv.find('\n', start);
    if (end == std::string::npos) end = csv.size();
    const std::string line = csv.substr(start, end - start);
    size_t cut = 0;
    for (int field = 0; field < 22 && cut != std::string::npos; ++field) {
      cut = line.find(',', cut == 0 && field == 0 ? 0 : cut + 1);
    }
    out += (cut == std::string::npos ? line : line.substr(0, cut)) + "\n";
    start = end + 1;
  }
  return out;
}

// metrics.json without its "timings_ms" section (the last one; the file must be whole up to it).
std::string WithoutMetricTimings(const std::string& json) {
  const size_t at = json.find("\"timings_ms\"");
  return at == std::string::npos ? "no timings_ms in:\n" + json : json.substr(0, at);
}

// A real full disk: the run folder on a tmpfs too small for it (mounted here; needs root, as CI
// runs; skipped otherwise). The write that finds no space fails the run with exit 5 and one
// message naming the file and ENOSPC; every file written before it is whole (the same bytes as an
// unconstrained run's), none is left half-written under its final name or as a temporary, and
// there is no manifest. At 36 KiB the disk fills at map_points.csv (the small files take a 4 KiB
// page each, 28 KiB; map_points.csv 23 KiB), at 58 KiB at the map export (map.ply, 11 KiB).
TEST(OutputSafety, FullDiskOnATmpfsFailsTheRunWithExit5AndLeavesNothingHalfWritten) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const std::string reference = OutDir("full-disk-reference");
  const Result ok = RunInto("first-slice", kDataset, reference);
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  for (const int kib : {36, 58}) {
    const std::string mount = OutDir("full-disk-" + std::to_string(kib));
    fs::create_directories(mount);
    const Result m = Shell("mount -t tmpfs -o size=" + std::to_string(kib) + "k tmpfs " + mount);
    if (m.exit_code != 0) GTEST_SKIP() << "cannot mount a tmpfs here: " << m.output;
    const std::string out = mount + "/run";
    const Result r = RunInto("first-slice", kDataset, out);
    const std::vector<std::string> names = Names(out);
    std::map<std::string, std::string> contents;
    for (const std::string& n : names) contents[n] = ReadFile(out + "/" + n);
    Shell("umount " + mount);
    EXPECT_EQ(r.exit_code, 5) << kib << " KiB: " << r.output;
    EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << r.output;
    EXPECT_EQ(Count(r.output, out + "/"), 1u) << "one message naming the file: " << r.output;
    const std::string failed = kib == 36 ? "map_points.csv" : "map.ply";
    EXPECT_NE(r.output.find(out + "/" + failed), std::string::npos) << r.output;
    EXPECT_EQ(contents.count("manifest.yaml"), 0u) << kib;
    EXPECT_EQ(contents.count(failed), 0u) << kib;
    for (const auto& [name, text] : contents) {
      EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
      // frames.csv and metrics.json hold timings: compared without the milliseconds.
      const std::string ref = ReadFile(reference + "/" + name);
      if (name == "metrics.json") {
        EXPECT_EQ(WithoutMetricTimings(text), WithoutMetricTimings(ref))
            << kib << " KiB: " << name << " is not whole";
        continue;
      }
      const bool timed = name == "frames.csv";
      EXPECT_EQ(timed ? WithoutTimings(text) : text, timed ? WithoutTimings(ref) : ref)
          << kib << " KiB: " << name << " is not whole";
    }
    EXPECT_GE(contents.size(), 7u) << "the small files were written before the disk filled";
  }
}

}  // namespace
}  // namespace stereobench
