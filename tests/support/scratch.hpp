#pragma once
// A fresh folder for a test's files, under the build tree and unique to the running test.
//
// ctest runs every test in its own process and several at once, so a folder is keyed by the
// test's full name (Suite.Test), never by a counter or a fixed name that two processes share.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace papertrack::testing {

/// `<build>/test_scratch/<Suite.Test>/<name>`, emptied and created.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string test =
      info ? std::string(info->test_suite_name()) + "." + info->name() : "no_test";
  std::string safe = test;
  for (char& c : safe)
    if (c == '/') c = '_';  // parameterised tests have '/' in their names
  const auto dir = std::filesystem::path(PAPERTRACK_BINARY_DIR) / "test_scratch" / safe / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace papertrack::testing
