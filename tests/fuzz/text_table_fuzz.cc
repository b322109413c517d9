// The generic text table and its field parsers (text_table.h). The first byte picks the options.
// Properties: rows are in file order with 1-based lines; ' '-separated fields are never empty.
#include "fuzz_util.h"
#include "stereobench/error.h"
#include "stereobench/text_table.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  stereobench::TextTableOptions options;
  options.separator = (data[0] & 1) ? ' ' : ',';
  options.skip_comments = (data[0] & 2) != 0;
  options.has_header = (data[0] & 4) != 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::vector<stereobench::TextRow> rows =
      stereobench::ParseTextTable(text, "fuzz.csv", options);
  int last_line = 0;
  for (const stereobench::TextRow& row : rows) {
    SB_FUZZ_CHECK(row.line > last_line);
    last_line = row.line;
    SB_FUZZ_CHECK(!row.fields.empty());
    try {
      stereobench::ExpectColumns("fuzz.csv", row, 3, "a,b,c", (data[0] & 8) != 0);
    } catch (const stereobench::Error&) {
    }
    for (size_t c = 0; c <= row.fields.size(); ++c) {
      if (options.separator == ' ' && c < row.fields.size()) {
        SB_FUZZ_CHECK(!row.fields[c].empty());
      }
      try {
        (void)stereobench::ParseDoubleField("fuzz.csv", row, c, "value");
      } catch (const stereobench::Error&) {
      }
      try {
        (void)stereobench::ParseIntField("fuzz.csv", row, c, "value");
      } catch (const stereobench::Error&) {
      }
    }
  }
  return 0;
}
