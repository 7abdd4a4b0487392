// Chooses box_depth's kernel build by CPUID (box_depth_kernels.hpp): the widest
// instruction set built in that this CPU and its OS run.
#include <atomic>
#include <stdexcept>

#include "box_depth_kernels.hpp"

namespace rangefuse::engine {
namespace {

struct Isa {
  const char* name;
  BoxDepthKernel kernel;
  bool (*runs_here)() noexcept;
};

}  // namespace
}  // namespace rangefuse::engine

// isas[]: one row per build, narrowest first, each with a check of exactly the
// CPU features it was compiled for (cmake/rangefuse_isa.cmake).
#include "rangefuse_isas.hpp"

namespace rangefuse::engine {
namespace {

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

}  // namespace rangefuse::engine
