#pragma once
// What every harness of tests/fuzz shares (docs/reliability.md). A harness feeds one input to
// the code a user's file or a network peer reaches, and turns a broken contract into a crash that
// libFuzzer (or the corpus replay of the gcc builds) reports: an exception of a type the API does
// not document escapes (libFuzzer reports it), or an error message that is not one clear line.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string_view>

namespace papertrack::fuzz {

inline std::string_view text_of(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}
inline std::span<const std::uint8_t> bytes_of(const std::uint8_t* data, std::size_t size) {
  return {data, size};
}

/// Stops the run with `what`: the input broke a contract.
[[noreturn]] inline void broken(std::string_view what) {
  std::fprintf(stderr, "contract broken: %.*s\n", static_cast<int>(what.size()), what.data());
  std::abort();
}

/// An error for a user must be one line, and say something.
inline void expect_one_line(std::string_view message) {
  if (message.empty()) broken("an empty error message");
  if (message.find('\n') != std::string_view::npos) broken(message);
}

}  // namespace papertrack::fuzz
