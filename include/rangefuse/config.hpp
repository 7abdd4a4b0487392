// Configuration macros shared by every rangefuse header (rangefuse.hpp lists
// them all).
//
// RANGEFUSE_ISA_NAMESPACE: the inline namespace inside namespace rangefuse that
// holds every declaration (default isa_default). A translation unit compiled
// for another instruction set defines it (e.g. isa_avx2) before any rangefuse
// header, so that its inline functions get names of their own and the linker
// never merges them with another build's. Code names rangefuse::X either way.
//
// RANGEFUSE_PREFETCH(address): a read-prefetch hint on hosts with a data cache
// (x86 and AArch64 under GCC or Clang); nothing elsewhere, so a Cortex-M build
// executes no extra instruction. Defining it beforehand overrides the choice.
//
// RANGEFUSE_RESTRICT: a pointer qualifier promising that what the pointer
// writes is reached through no other pointer of the function (__restrict
// under GCC, Clang and MSVC; nothing elsewhere), so that stores through it
// need not reload the other operands.
#pragma once

#ifndef RANGEFUSE_ISA_NAMESPACE
#define RANGEFUSE_ISA_NAMESPACE isa_default
#endif

#ifndef RANGEFUSE_PREFETCH
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__) || defined(__aarch64__))
#define RANGEFUSE_PREFETCH(address) __builtin_prefetch((address), 0, 3)
#else
#define RANGEFUSE_PREFETCH(address) ((void)(address))
#endif
#endif

#ifndef RANGEFUSE_RESTRICT
#if defined(__GNUC__) || defined(_MSC_VER)
#define RANGEFUSE_RESTRICT __restrict
#else
#define RANGEFUSE_RESTRICT
#endif
#endif
