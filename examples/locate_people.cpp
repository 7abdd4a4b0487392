// Firmware-style ranging of detector boxes with the headers alone: fixed
// arrays, status checks instead of exceptions, no heap.
//
// Two people 1.7 m tall stand in front of a 1280x720 camera with a 70 degree
// horizontal field of view. From their boxes we recover the z-depth by triangle
// similarity, the pinhole bearing, and the REP-103 ground position.
#include <rangefuse/rangefuse.hpp>

#include <cstdio>

int main() {
  using namespace rangefuse;
  const auto camera = PinholeCamera<float>::from_fov(1280.0f, 720.0f, deg_to_rad(70.0f));
  if (!camera.ok()) {
    std::printf("camera: %s\n", status_message(camera.status));
    return 1;
  }
  constexpr float person_height_m = 1.7f;
  const Box<float> boxes[] = {{560.0f, 200.0f, 640.0f, 480.0f}, {900.0f, 260.0f, 950.0f, 415.0f}};
  for (const Box<float>& box : boxes) {
    const float depth = distance_from_size(camera.value.fy, person_height_m, box.height());
    const float bearing = camera.value.box_bearing(box);
    const float range = depth / std::cos(bearing);
    const Point2<float> ground = bev_from_camera(range, bearing);
    std::printf("depth %6.2f m  bearing %+6.2f deg  ground x %6.2f m  y %+6.2f m\n", static_cast<double>(depth),
                static_cast<double>(rad_to_deg(bearing)), static_cast<double>(ground.x), static_cast<double>(ground.y));
    // The ground x of an upright object equals its z-depth (docs/conventions.md, "Depth, not range").
    if (std::fabs(ground.x - depth) > 1e-4f * depth) return 1;
  }
  return 0;
}
