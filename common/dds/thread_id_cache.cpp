// The C library's syscall(), defined again by this program: SYS_gettid from a per-thread
// cache, everything else passed on. Why: thread_id_cache.hpp.
#include "dds/thread_id_cache.hpp"

#include <dlfcn.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

using SyscallFunction = long (*)(long, ...);

// The C library's syscall(): the next definition after this program's own.
SyscallFunction libc_syscall() {
  static const SyscallFunction next = [] {
    auto* found = reinterpret_cast<SyscallFunction>(dlsym(RTLD_NEXT, "syscall"));
    if (found == nullptr) {
      std::fputs("ddmr: cannot find the C library's syscall() (dlsym RTLD_NEXT)\n", stderr);
      std::abort();
    }
    return found;
  }();
  return next;
}

// 0: not asked yet (no thread has id 0).
thread_local long cached_thread_id = 0;

// A forked child's one thread is a copy of the forking thread, under a new id.
void forget_thread_id() { cached_thread_id = 0; }

bool cache_on_from_environment() {
  const char* value = std::getenv("DDMR_THREAD_ID_CACHE");
  if (value == nullptr || std::strcmp(value, "on") == 0) return true;
  if (std::strcmp(value, "off") == 0) return false;
  std::fprintf(stderr, "ddmr: DDMR_THREAD_ID_CACHE must be \"on\" or \"off\", not \"%s\"\n", value);
  std::_Exit(2);
}

// Set up as the program starts, before any thread of its own: later calls (perhaps from
// a signal handler) neither read the environment nor run dlsym.
const bool cache_on = [] {
  libc_syscall();
  pthread_atfork(nullptr, nullptr, forget_thread_id);
  return cache_on_from_environment();
}();

}  // namespace

extern "C" long syscall(long number, ...) noexcept {
  if (number == SYS_gettid && cache_on) {
    if (cached_thread_id == 0) cached_thread_id = libc_syscall()(SYS_gettid);
    return cached_thread_id;
  }
  // Six arguments, as many as a system call takes; those the caller did not pass are read
  // and passed on but ignored by the kernel, as the C library's own syscall() passes on
  // whatever its argument registers hold.
  va_list arguments;
  va_start(arguments, number);
  long a[6];
  for (long& argument : a) argument = va_arg(arguments, long);
  va_end(arguments);
  return libc_syscall()(number, a[0], a[1], a[2], a[3], a[4], a[5]);
}

namespace ddmr::dds {

bool thread_id_cache_active() {
  // What the dynamic linker gives a library that calls syscall(): this program's only if
  // the program exports it, which the linker does because libfastrtps refers to it.
  const auto global = reinterpret_cast<SyscallFunction>(dlsym(RTLD_DEFAULT, "syscall"));
  return cache_on && global == &syscall;
}

}  // namespace ddmr::dds
