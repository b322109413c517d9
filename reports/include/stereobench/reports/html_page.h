// A self-contained HTML report page: headings, paragraphs, tables and PNG images embedded as
// base64 data URIs, with a small inline style sheet. No external file, script or font.
#ifndef STEREOBENCH_REPORTS_HTML_PAGE_H_
#define STEREOBENCH_REPORTS_HTML_PAGE_H_

#include "stereobench/reports/table.h"

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace stereobench {

// Standard base64 (RFC 4648, with '=' padding).
std::string Base64Encode(const uint8_t* data, size_t size);
// Escapes & < > " for HTML text and attribute values.
std::string EscapeHtml(const std::string& text);

class HtmlPage {
 public:
  explicit HtmlPage(std::string title);

  // A section heading (<h2>) or a sub-heading (level 3..6).
  void AddSection(const std::string& title, int level = 2);
  // A paragraph of plain text (escaped).
  void AddParagraph(const std::string& text);
  // Preformatted text (escaped), e.g. a command line or a manifest excerpt.
  void AddPreformatted(const std::string& text);
  // A table, rendered with RenderHtml.
  void AddTable(const Table& table);
  // A PNG file's bytes as an <img> with a data URI, and a caption below it.
  void AddPng(const std::vector<uint8_t>& png, const std::string& caption);
  // An image (8-bit, 1 or 3 channels BGR) encoded as PNG. Throws Error(kIo) if encoding fails.
  void AddImage(const cv::Mat& image, const std::string& caption);
  // Trusted HTML, inserted as is.
  void AddRawHtml(const std::string& html);

  // The whole document.
  std::string Render() const;
  // Render() written with WriteFileAtomic; throws Error(kIo) naming the path on failure.
  void Write(const std::string& path) const;

 private:
  std::string title_;
  std::string body_;
};

}  // namespace stereobench

#endif  // STEREOBENCH_REPORTS_HTML_PAGE_H_
