#pragma once
// Command-line parsing shared by every papertrack program, so that all of them take flags the
// same way (--flag VALUE or --flag=VALUE), reject what they do not know, and report mistakes as
// one line with exit code 2.

#include <functional>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace papertrack::cli {

/// A mistake in the command line: reported as "PROGRAM: message", exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  /// `valued` flags take a value, `switches` do not; anything else starting with "--" is a
  /// UsageError, everything else is positional. "--help"/"-h" is always a switch.
  Args(int argc, const char* const* argv, std::set<std::string, std::less<>> valued,
       std::set<std::string, std::less<>> switches = {});

  bool has(std::string_view flag) const;
  std::optional<std::string> value(std::string_view flag) const;
  /// The value, or a UsageError naming the flag when it is missing.
  std::string required(std::string_view flag) const;
  /// Numeric values within [min, max]; a malformed or out-of-range value is a UsageError.
  double number(std::string_view flag, double fallback, double min, double max) const;
  int integer(std::string_view flag, int fallback, int min, int max) const;
  const std::vector<std::string>& positional() const { return positional_; }
  bool help() const { return has("--help"); }

 private:
  std::vector<std::pair<std::string, std::string>> values_;  // in order; last one wins
  std::set<std::string, std::less<>> seen_switches_;
  std::vector<std::string> positional_;
};

/// The items of a comma-separated flag value ("a,b,,c" -> a, b, c: empty items are dropped).
std::vector<std::string> split_list(const std::string& text);

/// Runs a program body: UsageError -> "PROGRAM: message (see --help)" and 2; any other
/// exception -> "PROGRAM: message" and 1; otherwise the body's exit code.
int run_main(std::string_view program, const std::function<int()>& body);

}  // namespace papertrack::cli
