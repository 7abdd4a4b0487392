// Configuration macros shared by every rangefuse header (rangefuse.hpp lists
// them all).
//
// RANGEFUSE_ISA_NAMESPACE: the inline namespace inside namespace rangefuse that
// holds every declaration (default isa_default). A translation unit compiled
// for another instruction set defines it (e.g. isa_avx2) before any rangefuse
// header, so that its inline functions get names of their own and the linker
// never merges them with another build's. Code names rangefuse::X either way.
#pragma once

#ifndef RANGEFUSE_ISA_NAMESPACE
#define RANGEFUSE_ISA_NAMESPACE isa_default
#endif
