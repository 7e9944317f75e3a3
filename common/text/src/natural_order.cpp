#include "papertrack/text/natural_order.hpp"

namespace papertrack::text {
namespace {

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

}  // namespace

bool natural_less(std::string_view a, std::string_view b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (is_digit(a[i]) && is_digit(b[j])) {
      std::size_t i_end = i, j_end = j;
      while (i_end < a.size() && is_digit(a[i_end]))
        ++i_end;
      while (j_end < b.size() && is_digit(b[j_end]))
        ++j_end;
      // Compare the numbers without leading zeros: longer is larger, then digit by digit.
      std::string_view x = a.substr(i, i_end - i), y = b.substr(j, j_end - j);
      const auto strip = [](std::string_view s) {
        while (s.size() > 1 && s.front() == '0')
          s.remove_prefix(1);
        return s;
      };
      const std::string_view xs = strip(x), ys = strip(y);
      if (xs.size() != ys.size()) return xs.size() < ys.size();
      if (xs != ys) return xs < ys;
      if (x.size() != y.size()) return x.size() < y.size();  // "01" after "1": fewer zeros first
      i = i_end;
      j = j_end;
    } else {
      if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

}  // namespace papertrack::text
