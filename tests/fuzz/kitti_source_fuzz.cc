// The KITTI source's readers of calib.txt, times.txt and poses/NN.txt
// (plugins/sources/kitti/kitti_source.cc, compiled into this target). The input's sections are
// calib.txt, times.txt and the poses file (left out when absent); the sequence folder holds two
// valid 4x3 image pairs (frames 0 and 1), so a good input opens and plays to the end. Encoders are
// not simulated (that is the simulator's business, not the readers'); an odd-sized input skips
// bad frames, an even-sized one fails on the first.
#include "fuzz_util.h"
#include "source_fuzz.h"

#include <opencv2/imgcodecs.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace {

const std::string& SequenceDir() {
  static const std::string dir = [] {
    const std::string root = stereobench::fuzz::ScratchDir() + "/kitti";
    const std::string d = root + "/sequences/06";
    std::filesystem::create_directories(d + "/image_0");
    std::filesystem::create_directories(d + "/image_1");
    std::filesystem::create_directories(root + "/poses");
    const cv::Mat image(3, 4, CV_8UC1, cv::Scalar(100));
    for (const char* name : {"/image_0/000000.png", "/image_0/000001.png", "/image_1/000000.png",
                             "/image_1/000001.png"}) {
      if (!cv::imwrite(d + name, image)) std::abort();
    }
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  size_t present = 0;
  const std::vector<std::string> sections =
      stereobench::fuzz::SplitSections(data, size, 3, &present);
  const std::string& dir = SequenceDir();
  const std::string poses = dir + "/../../poses/06.txt";
  stereobench::fuzz::WriteFile(dir + "/calib.txt", sections[0]);
  stereobench::fuzz::WriteFile(dir + "/times.txt", sections[1]);
  if (present >= 3) {
    stereobench::fuzz::WriteFile(poses, sections[2]);
  } else {
    std::filesystem::remove(poses);
  }
  stereobench::ParamValues params;
  params.Set("on_error", std::string(size % 2 ? "skip" : "fail"));
  params.Set("simulate_encoders", false);
  stereobench::fuzz::OpenAndRead(params, dir);
  return 0;
}
