// Uses the installed headers the way an embedding application would.
#include "imupose/core/error.hpp"
#include "imupose/model/detail/crc32.hpp"

#include <cstdio>
#include <string>

int main() {
  const std::string check = "123456789";
  const auto crc = imupose::detail::crc32(check.data(), check.size());
  try {
    throw imupose::InvalidArgument("consumer: exceptions usable");
  } catch (const imupose::Error& e) {
    std::printf("%s\n", e.what());
  }
  std::printf("crc32=%08x\n", static_cast<unsigned>(crc));
  return crc == 0xCBF43926U ? 0 : 1;
}
