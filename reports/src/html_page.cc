#include "stereobench/reports/html_page.h"

#include "stereobench/host/atomic_file.h"
#include "stereobench/reports/plot.h"

#include <algorithm>

namespace stereobench {

std::string Base64Encode(const uint8_t* data, size_t size) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const uint32_t v = (uint32_t{data[i]} << 16) | (uint32_t{data[i + 1]} << 8) | data[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == size) {
    const uint32_t v = uint32_t{data[i]} << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == size) {
    const uint32_t v = (uint32_t{data[i]} << 16) | (uint32_t{data[i + 1]} << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string EscapeHtml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

HtmlPage::HtmlPage(std::string title) : title_(std::move(title)) {}

void HtmlPage::AddSection(const std::string& title, int level) {
  const std::string h = "h" + std::to_string(std::clamp(level, 2, 6));
  body_ += "<" + h + ">" + EscapeHtml(title) + "</" + h + ">\n";
}

void HtmlPage::AddParagraph(const std::string& text) {
  body_ += "<p>" + EscapeHtml(text) + "</p>\n";
}

void HtmlPage::AddPreformatted(const std::string& text) {
  body_ += "<pre>" + EscapeHtml(text) + "</pre>\n";
}

void HtmlPage::AddTable(const Table& table) { body_ += RenderHtml(table); }

void HtmlPage::AddPng(const std::vector<uint8_t>& png, const std::string& caption) {
  body_ += "<figure><img alt=\"" + EscapeHtml(caption) + "\" src=\"data:image/png;base64," +
           Base64Encode(png.data(), png.size()) + "\"><figcaption>" + EscapeHtml(caption) +
           "</figcaption></figure>\n";
}

void HtmlPage::AddImage(const cv::Mat& image, const std::string& caption) {
  AddPng(EncodePng(image), caption);
}

void HtmlPage::AddRawHtml(const std::string& html) { body_ += html; }

std::string HtmlPage::Render() const {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         EscapeHtml(title_) +
         "</title>\n<style>\n"
         "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;"
         "color:#222}\n"
         "table.sb-table{border-collapse:collapse;margin:1em 0}\n"
         "table.sb-table th,table.sb-table td{padding:.25em .6em}\n"
         "table.sb-table thead tr:last-child th{border-bottom:1px solid #444}\n"
         "table.sb-table{border-top:2px solid #222;border-bottom:2px solid #222}\n"
         "table.sb-table caption{caption-side:top;text-align:left;padding-bottom:.4em}\n"
         "tr.sb-group th{font-style:italic;font-weight:normal;padding-top:.6em}\n"
         "td{font-variant-numeric:tabular-nums}\n"
         "figure{margin:1em 0}img{max-width:100%}figcaption{color:#555}\n"
         "pre{background:#f4f4f4;padding:.6em;overflow-x:auto}\n"
         "</style>\n</head>\n<body>\n<h1>" +
         EscapeHtml(title_) + "</h1>\n" + body_ + "</body>\n</html>\n";
}

void HtmlPage::Write(const std::string& path) const { WriteFileAtomic(path, Render()); }

}  // namespace stereobench
