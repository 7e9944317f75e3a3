#pragma once
// Text from a file or a peer, made fit for a one-line error message: control characters (a
// newline, a tab, a NUL) become \n, \t or \xNN, so that an error never spans lines and a
// terminal never receives an escape sequence from an input.

#include <string>
#include <string_view>

namespace papertrack::text {

/// `s` with every byte below 0x20, and 0x7f, escaped.
std::string one_line(std::string_view s);

}  // namespace papertrack::text
