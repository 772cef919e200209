// detail::HugePageBuffer: the requested number of doubles, writable and readable; blocks of 2 MB and
// more start on a 2 MB boundary and, where the kernel offers transparent huge pages, are eligible for
// them (/proc/self/smaps "THPeligible"); small blocks are plain memory; moving keeps the block.
#include "imupose/learn/detail/huge_page_buffer.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include "support/huge_page_checks.hpp"

namespace imupose::detail {
namespace {

// The THPeligible line of the /proc/self/smaps mapping that holds `p`, or -1 without one.
int thp_eligible(const void* p) {
  std::ifstream in("/proc/self/smaps");
  const auto at = reinterpret_cast<std::uintptr_t>(p);
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    std::uintptr_t lo = 0;
    std::uintptr_t hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= at && at < hi;
      continue;
    }
    if (inside && line.rfind("THPeligible:", 0) == 0) return std::stoi(line.substr(12));
  }
  return -1;
}

TEST(HugePageBuffer, HoldsTheRequestedDoubles) {
  for (const std::size_t count : {std::size_t{1}, std::size_t{1000}, std::size_t{3} << 20U}) {
    HugePageBuffer b(count);
    ASSERT_EQ(b.size(), count);
    ASSERT_NE(b.data(), nullptr);
    for (std::size_t i = 0; i < count; i += 4099) b.data()[i] = static_cast<double>(i);
    b.data()[count - 1] = -1.0;
    for (std::size_t i = 0; i + 1 < count; i += 4099) ASSERT_EQ(b.data()[i], static_cast<double>(i));
    EXPECT_EQ(b.data()[count - 1], -1.0);
  }
  const HugePageBuffer empty;
  EXPECT_EQ(empty.size(), 0U);
  EXPECT_EQ(empty.data(), nullptr);
}

TEST(HugePageBuffer, LargeBlocksStartOnAHugePage) {
  HugePageBuffer b(std::size_t{9} << 20U);  // 72 MB, a 3000-frame kernel table
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.data()) % HugePageBuffer::kHugePage, 0U);
  const double* before = b.data();
  HugePageBuffer moved = std::move(b);
  EXPECT_EQ(moved.data(), before);
  EXPECT_EQ(moved.size(), std::size_t{9} << 20U);
  EXPECT_EQ(b.data(), nullptr);  // NOLINT(bugprone-use-after-move): the moved-from state is part of the API
}

TEST(HugePageBuffer, LargeBlocksAreEligibleForTransparentHugePages) {
#ifndef __linux__
  GTEST_SKIP() << "transparent huge pages are a Linux feature";
#endif
  SKIP_WITHOUT_TRANSPARENT_HUGE_PAGES();
  HugePageBuffer b(std::size_t{1} << 20U);  // 8 MB
  for (std::size_t i = 0; i < b.size(); i += 512) b.data()[i] = 1.0;
  const int eligible = thp_eligible(b.data());
  if (eligible < 0) GTEST_SKIP() << "this kernel's smaps has no THPeligible field";
  EXPECT_EQ(eligible, 1);
}

TEST(HugePageBuffer, OrdinaryPagesAreAskedForWhenRequested) {
#ifndef __linux__
  GTEST_SKIP() << "transparent huge pages are a Linux feature";
#endif
  SKIP_WITHOUT_TRANSPARENT_HUGE_PAGES();
  HugePageBuffer b(std::size_t{1} << 20U, HugePageBuffer::Pages::kOrdinary);  // 8 MB
  for (std::size_t i = 0; i < b.size(); i += 512) b.data()[i] = 1.0;
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.data()) % HugePageBuffer::kHugePage, 0U);
  const int eligible = thp_eligible(b.data());
  if (eligible < 0) GTEST_SKIP() << "this kernel's smaps has no THPeligible field";
  EXPECT_EQ(eligible, 0);  // MADV_NOHUGEPAGE, even where THP is "always"
}

}  // namespace
}  // namespace imupose::detail
