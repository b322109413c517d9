// Internal to the core library: the small string helpers several of its files share.
#ifndef STEREOBENCH_CORE_SRC_STRINGS_H_
#define STEREOBENCH_CORE_SRC_STRINGS_H_

#include <cctype>
#include <cstdio>
#include <string>
#include <vector>

namespace stereobench {
namespace internal {

// ASCII lower case.
inline std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// `s` without leading and trailing blanks (space, tab, CR, LF).
inline std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// `v` in fixed notation with `digits` decimals ("%.*f").
inline std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// "a, b, c".
inline std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace internal
}  // namespace stereobench

#endif  // STEREOBENCH_CORE_SRC_STRINGS_H_
