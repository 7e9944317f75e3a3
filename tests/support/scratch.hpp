#pragma once
// A fresh folder for a test's files, under the build tree and unique to the running test.
//
// ctest runs every test in its own process and several at once, so a folder is keyed by the
// test's full name (Suite.Test), never by a counter or a fixed name that two processes share.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace papertrack::testing {

/// `<build>/test_scratch/<Suite.Test>/<name>`, emptied and created. Outside a test (in
/// SetUpTestSuite) `<Suite>.pid<pid>`: every test of the suite runs in a process of its own and
/// sets the suite up again.
inline std::filesystem::path scratch_dir(const std::string& name) {
  auto* unit = ::testing::UnitTest::GetInstance();
  const ::testing::TestInfo* info = unit->current_test_info();
  const ::testing::TestSuite* suite = unit->current_test_suite();
  const std::string test = info ? std::string(info->test_suite_name()) + "." + info->name()
                           : suite
                               ? std::string(suite->name()) + ".pid" + std::to_string(::getpid())
                               : "pid" + std::to_string(::getpid());
  std::string safe = test;
  for (char& c : safe)
    if (c == '/') c = '_';  // parameterised tests have '/' in their names
  const auto dir = std::filesystem::path(PAPERTRACK_BINARY_DIR) / "test_scratch" / safe / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace papertrack::testing
