// The syscall() that every program linking ddmr_dds defines (common/dds/thread_id_cache):
// it is the one the dynamic linker gives Fast DDS, it answers SYS_gettid with the calling
// thread's own id (in a forked child too), and it passes every other call on with its
// arguments and errno.
#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <set>
#include <thread>
#include <vector>

#include <sys/mman.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dds/thread_id_cache.hpp"

namespace {

// The kernel's answer: glibc's gettid() makes the system call itself, not through syscall().
long kernel_thread_id() { return static_cast<long>(gettid()); }

TEST(ThreadIdCache, is_the_syscall_fast_dds_gets) { EXPECT_TRUE(ddmr::dds::thread_id_cache_active()); }

TEST(ThreadIdCache, answers_each_thread_its_own_id_every_time) {
  EXPECT_EQ(syscall(SYS_gettid), kernel_thread_id());
  EXPECT_EQ(syscall(SYS_gettid), kernel_thread_id());  // now from the cache
  constexpr int kThreads = 4;
  std::vector<long> cached(kThreads), kernel(kThreads), again(kThreads);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i)
    threads.emplace_back([&, i] {
      cached[i] = syscall(SYS_gettid);
      again[i] = syscall(SYS_gettid);
      kernel[i] = kernel_thread_id();
    });
  for (auto& t : threads) t.join();
  std::set<long> distinct{kernel_thread_id()};
  for (int i = 0; i < kThreads; ++i) {
    EXPECT_EQ(cached[i], kernel[i]) << "thread " << i;
    EXPECT_EQ(again[i], kernel[i]) << "thread " << i;
    distinct.insert(cached[i]);
  }
  EXPECT_EQ(distinct.size(), static_cast<std::size_t>(kThreads + 1));
}

TEST(ThreadIdCache, a_forked_child_gets_its_own_id_not_its_parents) {
  const long parent = syscall(SYS_gettid);  // cached in the parent before the fork
  ASSERT_EQ(parent, kernel_thread_id());
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const long id = syscall(SYS_gettid);
    _exit(id == static_cast<long>(getpid()) && id != parent ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the child's syscall(SYS_gettid) was not its own id";
}

TEST(ThreadIdCache, passes_other_calls_on_with_their_arguments_and_errno) {
  EXPECT_EQ(syscall(SYS_getpid), static_cast<long>(getpid()));

  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const char text[] = "abc";
  EXPECT_EQ(syscall(SYS_write, fds[1], text, 3), 3);  // three arguments
  char back[4] = {};
  ASSERT_EQ(read(fds[0], back, 3), 3);
  EXPECT_STREQ(back, "abc");
  close(fds[0]);
  close(fds[1]);

  // All six: an anonymous mapping, written and read.
  const long page = syscall(SYS_mmap, nullptr, 4096, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(page, -1L) << std::strerror(errno);
  auto* bytes = reinterpret_cast<unsigned char*>(page);
  bytes[4095] = 7;
  EXPECT_EQ(bytes[4095], 7);
  EXPECT_EQ(munmap(bytes, 4096), 0);

  errno = 0;
  EXPECT_EQ(syscall(SYS_close, -1), -1L);
  EXPECT_EQ(errno, EBADF);
}

}  // namespace
