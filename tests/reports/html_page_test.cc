// The self-contained HTML page: base64, escaping, embedded images, atomic write.
#include "stereobench/reports/html_page.h"

#include "stereobench/host/atomic_file.h"
#include "stereobench/reports/plot.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <string>
#include <unistd.h>

namespace stereobench {
namespace {

std::string B64(const std::string& s) {
  return Base64Encode(reinterpret_cast<const uint8_t*>(s.data()), s.size());
}

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(B64(""), "");
  EXPECT_EQ(B64("f"), "Zg==");
  EXPECT_EQ(B64("fo"), "Zm8=");
  EXPECT_EQ(B64("foo"), "Zm9v");
  EXPECT_EQ(B64("foob"), "Zm9vYg==");
  EXPECT_EQ(B64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(B64("foobar"), "Zm9vYmFy");
  const uint8_t high[] = {0xff, 0xfe, 0x00};
  EXPECT_EQ(Base64Encode(high, 3), "//4A");
}

TEST(HtmlPage, SectionsTablesAndEmbeddedPng) {
  HtmlPage page("Run <42>");
  page.AddSection("ATE");
  page.AddParagraph("a & b");
  Table t;
  t.title = "T";
  t.units = "m";
  t.AddColumn("rmse");
  t.AddRow({Cell::Number(0.123456, 4)});
  page.AddTable(t);
  cv::Mat img(20, 30, CV_8UC3, cv::Scalar(0, 0, 255));
  const std::vector<uint8_t> png = EncodePng(img);
  page.AddPng(png, "red square");
  const std::string html = page.Render();
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<title>Run &lt;42&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<h2>ATE</h2>"), std::string::npos);
  EXPECT_NE(html.find("<p>a &amp; b</p>"), std::string::npos);
  EXPECT_NE(html.find("<td style=\"text-align:right\">0.1235</td>"), std::string::npos);
  EXPECT_NE(html.find("src=\"data:image/png;base64," + Base64Encode(png.data(), png.size()) + "\""),
            std::string::npos);
  // Self-contained: no external reference.
  EXPECT_EQ(html.find("http"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  // The embedded bytes decode back to the image.
  const cv::Mat back = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_EQ(back.size(), img.size());
  EXPECT_EQ(back.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 255));

  const std::string path = ::testing::TempDir() + "/sb_page_" + std::to_string(getpid()) + ".html";
  page.Write(path);
  EXPECT_EQ(ReadFileOrThrow(path), html);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace stereobench
