#pragma once
// Thread ids without a system call, for Fast DDS.
//
// Debian builds Fast DDS 2.9.1 with its assertions on. On the reader path they check, at
// each step of the reliable protocol, that the calling thread holds the reader's mutex,
// and each check asks the kernel for the thread's id: syscall(SYS_gettid), about 9 times
// per sample received. Where a system call is dear (a VM: about 0.9 us each here), that
// made lockstep runs more than twice as slow (docs/dds-notes.md).
//
// thread_id_cache.cpp is compiled into every program that links ddmr_dds (CMake
// INTERFACE_SOURCES: an object of the program itself, so that its syscall() is the one the
// dynamic linker gives Fast DDS). That syscall() answers SYS_gettid from a per-thread cache
// (cleared in a forked child) and passes every other call to the C library's unchanged.
//
// DDMR_THREAD_ID_CACHE=off (read once, as the program starts) passes SYS_gettid on too,
// for comparison; any value but "on" or "off" stops the program before main, with exit 2.
namespace ddmr::dds {

// True when the syscall() that Fast DDS calls in this program is the caching one and the
// cache is on.
bool thread_id_cache_active();

}  // namespace ddmr::dds
