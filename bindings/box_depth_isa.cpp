// Chooses box_depth's kernel build by CPUID (box_depth_kernels.hpp): the widest
// instruction set built in that this CPU and its OS run.
#include <atomic>
#include <stdexcept>

#include "box_depth_kernels.hpp"

namespace rangefuse::bindings::kernels {

int box_depth_baseline(const BoxDepthJob& job) noexcept;
#if defined(RANGEFUSE_X86_KERNELS)
int box_depth_avx2(const BoxDepthJob& job) noexcept;
int box_depth_avx512(const BoxDepthJob& job) noexcept;
#endif

namespace {

struct Isa {
  const char* name;
  BoxDepthKernel kernel;
  bool (*runs_here)();
};

bool always() { return true; }
#if defined(RANGEFUSE_X86_KERNELS)
// __builtin_cpu_supports also checks that the OS saves the wider registers (XCR0).
bool has_avx2() {
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2");
}
bool has_avx512() {
  return has_avx2() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq");
}
#endif

// Narrowest first; the flags of each build are in bindings/CMakeLists.txt.
constexpr Isa isas[] = {
    {"baseline", box_depth_baseline, always},
#if defined(RANGEFUSE_X86_KERNELS)
    {"avx2", box_depth_avx2, has_avx2},
    {"avx512", box_depth_avx512, has_avx512},
#endif
};

const Isa* widest() {
  const Isa* best = &isas[0];
  for (const Isa& isa : isas) {
    if (isa.runs_here()) best = &isa;
  }
  return best;
}

std::atomic<const Isa*>& current() {
  static std::atomic<const Isa*> chosen{widest()};
  return chosen;
}

}  // namespace

BoxDepthKernel box_depth_kernel() noexcept { return current().load(std::memory_order_relaxed)->kernel; }

std::vector<std::string> available_isas() {
  std::vector<std::string> names;
  for (const Isa& isa : isas) {
    if (isa.runs_here()) names.emplace_back(isa.name);
  }
  return names;
}

std::string current_isa() { return current().load()->name; }

void set_isa(const std::string& name) {
  std::string known;
  for (const Isa& isa : isas) {
    known += std::string(known.empty() ? "'" : ", '") + isa.name + "'";
    if (name != isa.name) continue;
    if (!isa.runs_here()) {
      throw std::invalid_argument(
          "isa '" + name + "' is built in but this CPU does not run it; rf.available_isas() lists those it does");
    }
    current().store(&isa);
    return;
  }
  throw std::invalid_argument("isa must be one of " + known + " (those built into this module); got '" + name + "'");
}

}  // namespace rangefuse::bindings::kernels
