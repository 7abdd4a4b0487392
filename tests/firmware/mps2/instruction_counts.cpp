// Instruction counts of the firmware stages on the emulated Cortex-M4 (QEMU's
// mps2-an386 run with -icount shift=0: one virtual nanosecond per instruction).
// SysTick counts the 25 MHz system clock of that virtual time; the ticks are
// turned into instructions by a calibration loop of a known instruction count
// (a two-instruction subs/bne loop), so no clock rate is assumed. Prints, per
// stage: instructions, and the budget it is held to.
//   - the uint16 median of a 64x48 box (budget 60k);
//   - a Kalman tracker update of 16 tracks by 16 observations (budget 150k);
//   - a whole frame of examples/firmware_pipeline.cpp's kind: the median, the
//     LIDAR sector, three rangers, their fusion and the tracker update.
// Exits non-zero when a stage fails its own check (not on a budget: the figures
// are reported).
#include <rangefuse/box_depth.hpp>
#include <rangefuse/camera.hpp>
#include <rangefuse/frame.hpp>
#include <rangefuse/fusion.hpp>
#include <rangefuse/rangers.hpp>
#include <rangefuse/ranging.hpp>
#include <rangefuse/scan.hpp>
#include <rangefuse/tracker.hpp>
#include <rangefuse/uncertainty.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>

namespace {

using namespace rangefuse;

volatile std::uint32_t& reg(std::uintptr_t address) { return *reinterpret_cast<volatile std::uint32_t*>(address); }
constexpr std::uintptr_t syst_csr = 0xE000E010, syst_rvr = 0xE000E014, syst_cvr = 0xE000E018;

void start_systick() {
  reg(syst_rvr) = 0xFFFFFF;  // the 24-bit maximum: a stage must take fewer ticks
  reg(syst_cvr) = 0;
  reg(syst_csr) = 5;  // enabled, the processor clock, no interrupt
}

std::uint32_t now() { return reg(syst_cvr); }
std::uint32_t ticks_since(std::uint32_t start) { return (start - now()) & 0xFFFFFF; }  // it counts down

// Instructions per SysTick tick: a loop of 2 * n instructions (subs, bne).
double instructions_per_tick() {
  constexpr std::uint32_t n = 200000;
  std::uint32_t left = n;
  const std::uint32_t start = now();
  __asm volatile("1: subs %0, %0, #1\n bne 1b" : "+r"(left) : : "cc");
  return 2.0 * n / ticks_since(start);
}

constexpr int kWidth = 320, kHeight = 240;
std::uint16_t depth_mm[kHeight * kWidth];
float scan_ranges[LaserScan<float>::hokuyo_beams];
std::uint32_t scratch_counts[detail::radix_counters];
KalmanTracker<16, 16, float> tracker16;  // static: its cost matrix is not for the stack

// One stage's figure, and its budget when it has one (budget 0: none).
void report(const char* stage, double instructions, double budget) {
  if (budget == 0) {
    std::printf("%-56s %9.0f instructions\n", stage, instructions);
    return;
  }
  std::printf("%-56s %9.0f instructions (budget %.0f: %s)\n", stage, instructions, budget,
              instructions <= budget ? "within" : "over");
}

}  // namespace

int main() {
  start_systick();
  const double per_tick = instructions_per_tick();
  std::printf("calibration: %.2f instructions per SysTick tick\n", per_tick);
  std::uint32_t seed = 1;
  for (std::uint16_t& d : depth_mm)
    d = static_cast<std::uint16_t>(1000 + (seed = seed * 1664525u + 1013904223u) % 4000);
  // 1. The median of a 64 x 48 uint16 box.
  const auto image = ImageView<std::uint16_t>::contiguous(depth_mm, kHeight, kWidth);
  if (!image.ok()) return 1;
  BasicBoxDepthOptions<float> options;
  options.scale = 0.001f;
  const Box<float> box{100.0f, 80.0f, 164.0f, 128.0f};
  const ScratchSize need =
      box_depth_scratch_size<std::uint16_t>(max_box_pixels(image.value, &box, 1, options), options);
  if (need.values != 0 || need.counts > sizeof(scratch_counts) / sizeof(scratch_counts[0])) return 1;
  const BoxDepthScratch<std::uint16_t> scratch{nullptr, 0, scratch_counts, need.counts};
  BasicDepthValue<float> median{};
  std::uint32_t start = now();
  if (box_depth(image.value, &box, 1, options, scratch, &median) != Status::ok || median.count != 64 * 48) return 1;
  report("median of a 64x48 uint16 box", ticks_since(start) * per_tick, 60000);
  // 2. A tracker update of 16 tracks by 16 observations (people 2 m apart, walking).
  TrackerOptions<float> tracking;
  if (tracker16.reset(tracking) != Status::ok) return 1;
  PositionObservation<float> z[16];
  std::int64_t ids[16];
  double update = 0;
  for (int frame = 0; frame < 5; ++frame) {
    for (int i = 0; i < 16; ++i) z[i] = {4.0f + 0.05f * frame, 2.0f * i - 15.0f + 0.1f * frame, 0.04f, 0.0f, 0.04f};
    start = now();
    if (tracker16.update(z, 16, 0.1f * frame, ids) != Status::ok) return 1;
    update = ticks_since(start) * per_tick;  // the last: every track is live and matched
  }
  for (int i = 0; i < 16; ++i) {
    if (ids[i] != i) return 1;
  }
  report("tracker update, 16 tracks x 16 observations", update, 150000);
  // 3. A whole frame: median, LIDAR sector, three rangers, fusion, tracker.
  const auto camera = PinholeCamera<float>::from_fov(float(kWidth), float(kHeight), deg_to_rad(70.0f));
  const auto gate = FusionGate<float>::create(0.997f);
  auto tracker = KalmanTracker<4, 4, float>::create(tracking);
  for (float& r : scan_ranges) r = 6.0f;
  const auto scan = LaserScan<float>::hokuyo_utm30lx(scan_ranges, LaserScan<float>::hokuyo_beams, 0.1f, 30.0f);
  if (!camera.ok() || !gate.ok() || !tracker.ok() || !scan.ok()) return 1;
  const Box<float> person{140.0f, 60.0f, 180.0f, 180.0f};
  start = now();
  if (box_depth(image.value, &person, 1, options, scratch, &median) != Status::ok) return 1;
  // The rangers and the fusion of frame.hpp, as examples/firmware_pipeline.cpp runs them.
  BoxRay<float> ray;
  locate_boxes(camera.value, &person, 0, 1, &ray);
  const SizePriorParams<float> size_prior{1.7f, 0.07f, 1.0f, 0.02f};
  const DepthMapNoise<float> depth_noise{0.004f, 0.0f, 1.0f, 0.02f};
  const LaserSectorParams<float> lidar{Mount<float>{}, 0.03f, 0.3f};
  const float no_spread = 0.0f;
  const std::int64_t count = median.count;
  Estimate<float> e[3];
  size_prior_estimates(size_prior, camera.value, &person, &ray, 1, &e[0]);
  depth_map_estimates(depth_noise, options.stat, camera.value, &person, &ray, &median.value, &no_spread, &count, 1,
                      &e[1]);
  laser_sector_estimates(lidar, camera.value, scan.value, &person, 1, &e[2]);
  const Estimate<float>* sources[3] = {&e[0], &e[1], &e[2]};
  Fused<float> fused;
  fuse_boxes(camera.value, gate.value, sources, 3, &ray, 1, &fused);
  const ObservationRow<float> row = observation_row(fused.depth, ray.bearing, fused.xy, fused.cov);
  const PositionObservation<float> seen = tracker_observation(row, 0u, 0.25f);
  std::int64_t id = -1;
  if (tracker.value.update(&seen, 1, 0.0f, &id) != Status::ok) return 1;
  const double frame = ticks_since(start) * per_tick;
  if (fused.sources == 0 || id != 0) return 1;
  report("whole frame: one person, three rangers, fusion, tracker", frame, 0);
  return 0;
}
