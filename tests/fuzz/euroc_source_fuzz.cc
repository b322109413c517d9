// The EuRoC source's readers of cam0/sensor.yaml, cam1/sensor.yaml, cam{0,1}/data.csv and the
// ground-truth data.csv (plugins/sources/euroc/euroc_source.cc, compiled into this target), and
// the rectification set up from the sensor files. The input's sections are those five files (the
// ground truth left out when absent). Both data/ folders hold 8x6 images 1.png, 2.png and 3.png,
// so an input naming them with an 8x6 resolution plays to the end. Encoders are not simulated;
// an odd-sized input skips bad frames, an even-sized one fails on the first.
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
    const std::string d = stereobench::fuzz::ScratchDir() + "/euroc/mav0";
    const cv::Mat image(6, 8, CV_8UC1, cv::Scalar(100));
    for (const char* cam : {"/cam0", "/cam1"}) {
      std::filesystem::create_directories(d + cam + "/data");
      for (const char* name : {"/data/1.png", "/data/2.png", "/data/3.png"}) {
        if (!cv::imwrite(d + cam + name, image)) std::abort();
      }
    }
    std::filesystem::create_directories(d + "/state_groundtruth_estimate0");
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* kFiles[] = {"cam0/sensor.yaml", "cam1/sensor.yaml", "cam0/data.csv",
                                 "cam1/data.csv", "state_groundtruth_estimate0/data.csv"};
  size_t present = 0;
  const std::vector<std::string> sections =
      stereobench::fuzz::SplitSections(data, size, 5, &present);
  const std::string& dir = SequenceDir();
  for (size_t i = 0; i < 5; ++i) {
    const std::string path = dir + "/" + kFiles[i];
    if (i < 4 || i < present) {
      stereobench::fuzz::WriteFile(path, sections[i]);
    } else {
      std::filesystem::remove(path);
    }
  }
  stereobench::ParamValues params;
  params.Set("on_error", std::string(size % 2 ? "skip" : "fail"));
  params.Set("simulate_encoders", false);
  stereobench::fuzz::OpenAndRead(params, dir);
  return 0;
}
