// SPDX-License-Identifier: MIT
// The memory check before a run (experiment/size_limits.hpp) compares with what the
// process can use: memory available now and its address-space limit, here set by
// setrlimit(2) in a child process.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "pggpm/experiment/size_limits.hpp"

namespace {

double mapped_bytes() {
  unsigned long long pages = 0;
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return -1;
  const bool ok = std::fscanf(f, "%llu", &pages) == 1;
  std::fclose(f);
  return ok ? static_cast<double>(pages) * static_cast<double>(::sysconf(_SC_PAGESIZE)) : -1;
}

TEST(UsableMemory, IsAvailableMemoryWithoutALimit) {
  struct rlimit r {};
  ASSERT_EQ(::getrlimit(RLIMIT_AS, &r), 0);
  if (r.rlim_cur != RLIM_INFINITY) GTEST_SKIP() << "this process already has an address-space limit";
  std::string what;
  const double usable = pggpm::experiment::usable_memory_bytes(&what);
  EXPECT_GT(usable, 0);
  EXPECT_LE(usable, pggpm::experiment::physical_memory_bytes());
  EXPECT_EQ(what, "available memory");
}

// The child sets its limit to what it maps now plus 1 GiB: the usable memory is then
// at most 1 GiB, named as the limit, and a 3 GB run is refused with that name.
TEST(UsableMemory, FollowsAnAddressSpaceLimitSetInAChild) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const double gib = 1024.0 * 1024 * 1024, mapped = mapped_bytes();
    struct rlimit r {};
    if (mapped < 0 || ::getrlimit(RLIMIT_AS, &r) != 0) ::_exit(10);
    r.rlim_cur = static_cast<rlim_t>(mapped + gib);
    if (r.rlim_max != RLIM_INFINITY && r.rlim_cur > r.rlim_max) ::_exit(11);
    if (::setrlimit(RLIMIT_AS, &r) != 0) ::_exit(12);
    std::string what;
    const double usable = pggpm::experiment::usable_memory_bytes(&what);
    if (!(usable > 0.5 * gib && usable <= gib)) ::_exit(13);
    if (what.find("address-space limit (RLIMIT_AS") != 0) ::_exit(14);
    pggpm::experiment::MemoryBudget m;
    m.check("batch_size", 1000000, 1e6, 3e9, "the minibatch");
    try {
      m.check_total(1, usable, what);
      ::_exit(15);
    } catch (const std::invalid_argument& e) {
      const std::string s = e.what();
      if (s.find("of address-space limit (RLIMIT_AS") == std::string::npos ||
          s.find("the largest part is batch_size") == std::string::npos)
        ::_exit(16);
    }
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  // 10-12: the limit could not be set; 13: usable memory not within the limit; 14: not
  // named as the limit; 15: a 3 GB run passed; 16: the message does not name it.
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
