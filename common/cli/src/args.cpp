#include "papertrack/cli/args.hpp"

#include <charconv>
#include <cmath>
#include <iostream>
#include <sstream>

namespace papertrack::cli {

Args::Args(int argc, const char* const* argv, std::set<std::string, std::less<>> valued,
           std::set<std::string, std::less<>> switches) {
  switches.insert("--help");
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "-h") arg = "--help";
    if (arg.size() < 2 || arg.compare(0, 2, "--") != 0 || arg == "--") {
      positional_.push_back(arg);
      continue;
    }
    std::string flag = arg, inline_value;
    const bool has_inline = arg.find('=') != std::string::npos;
    if (has_inline) {
      flag = arg.substr(0, arg.find('='));
      inline_value = arg.substr(arg.find('=') + 1);
    }
    if (switches.count(flag)) {
      if (has_inline) throw UsageError(flag + " takes no value");
      seen_switches_.insert(flag);
    } else if (valued.count(flag)) {
      if (!has_inline) {
        if (i + 1 >= argc) throw UsageError(flag + " needs a value");
        inline_value = argv[++i];
      }
      values_.emplace_back(flag, inline_value);
    } else {
      throw UsageError("unknown option " + flag);
    }
  }
}

bool Args::has(std::string_view flag) const {
  if (seen_switches_.count(flag)) return true;
  for (const auto& [f, v] : values_)
    if (f == flag) return true;
  return false;
}

std::optional<std::string> Args::value(std::string_view flag) const {
  std::optional<std::string> found;
  for (const auto& [f, v] : values_)
    if (f == flag) found = v;
  return found;
}

std::string Args::required(std::string_view flag) const {
  auto v = value(flag);
  if (!v) throw UsageError(std::string(flag) + " is required");
  return *v;
}

double Args::number(std::string_view flag, double fallback, double min, double max) const {
  const auto text = value(flag);
  if (!text) return fallback;
  double v = 0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), v);
  if (ec != std::errc() || end != text->data() + text->size() || !std::isfinite(v))
    throw UsageError(std::string(flag) + " expects a number, got '" + *text + "'");
  if (v < min || v > max)
    throw UsageError(std::string(flag) + " must be in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "], got " + *text);
  return v;
}

int Args::integer(std::string_view flag, int fallback, int min, int max) const {
  const auto text = value(flag);
  if (!text) return fallback;
  int v = 0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), v);
  if (ec != std::errc() || end != text->data() + text->size())
    throw UsageError(std::string(flag) + " expects a whole number, got '" + *text + "'");
  if (v < min || v > max)
    throw UsageError(std::string(flag) + " must be in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "], got " + *text);
  return v;
}

int run_main(std::string_view program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << program << ": " << e.what() << " (see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 1;
  }
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace papertrack::cli
