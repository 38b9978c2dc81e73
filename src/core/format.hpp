#pragma once

// Numbers and lists as text, in one place (on fmt): every output file writes its numbers with
// number(), so a file is byte-identical whenever its values are, and reads back exactly.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>

namespace rampmerge::format {

// The shortest decimal text that reads back as exactly v, fixed or scientific, whichever is
// shorter ("25", "0.1", "1e-04", "-1.5e-07"; std::to_chars); -0 is "0".
inline std::string number(double v) {
  if (v == 0.0) return "0";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A TOML float: integral values below 1e15 in fixed notation with one decimal ("1000000.0"),
// others as the fewest significant digits that read back exactly ("0.001", "1e-06").
inline std::string toml_number(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return fmt::format("{:.1f}", v);
  std::string s;
  for (int prec = 1; prec <= 17; ++prec) {
    s = fmt::format("{:.{}g}", v, prec);
    if (std::strtod(s.c_str(), nullptr) == v) break;
  }
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // (n: nan, inf)
  return s;
}

// The exact value as a hexadecimal float ("0x1.8p+1"), for files that must round-trip bits.
inline std::string hex(double v) { return fmt::format("{:a}", v); }

// Three decimals ("2.500"), for table cells people compare by eye.
inline std::string fixed3(double v) { return fmt::format("{:.3f}", v); }

// At most 6 significant digits ("0.333333", "1e+06"), for messages people read.
inline std::string brief(double v) { return fmt::format("{:g}", v); }

// A share in % with one decimal ("12.5"), or "-" when there is nothing to share.
inline std::string percent(long long part, long long whole) {
  return whole <= 0 ? std::string("-")
                    : fmt::format("{:.1f}", 100.0 * double(part) / double(whole));
}

// The elements of r, each as fmt formats it, between sep ("1, 2, 3").
template <class Range>
std::string join(const Range& r, std::string_view sep) {
  return fmt::format("{}", fmt::join(r, sep));
}

// The numbers of r with number(), between sep.
template <class Range>
std::string join_numbers(const Range& r, std::string_view sep) {
  std::string s;
  for (const auto& v : r) {
    if (!s.empty()) s += sep;
    s += number(double(v));
  }
  return s;
}

// A CSV field: quoted (with quotes doubled) when it holds a comma, a quote or a line break.
inline std::string csv_field(std::string_view s) {
  if (s.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(s);
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

}  // namespace rampmerge::format
