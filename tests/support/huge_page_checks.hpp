// Shared by the tests that check real transparent huge pages (the server's heap collapse, the SVM
// kernel tables' buffer): they skip where the kernel cannot give any, i.e. under user-mode emulation
// (qemu-user accepts madvise() without passing it to the kernel) or with THP set to "never".
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace imupose::testing {

/// True when /sys/kernel/mm/transparent_hugepage/enabled is missing or says [never].
inline bool transparent_huge_pages_off() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::stringstream s;
  s << in.rdbuf();
  const std::string mode = s.str();
  return mode.empty() || mode.find("[never]") != std::string::npos;
}

}  // namespace imupose::testing

#ifdef IMUPOSE_TEST_EMULATOR
#define SKIP_WITHOUT_TRANSPARENT_HUGE_PAGES() \
  GTEST_SKIP() << "under user-mode emulation madvise() does not reach the kernel"
#else
#define SKIP_WITHOUT_TRANSPARENT_HUGE_PAGES() \
  if (imupose::testing::transparent_huge_pages_off()) GTEST_SKIP() << "transparent huge pages are off here"
#endif
