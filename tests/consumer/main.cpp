// Exits 0 when the installed headers reproduce the Trajectories paper's
// triangle-similarity example (eqs. 2-3): 302.2529 cm.
#include <rangefuse/rangefuse.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const double focal = rangefuse::focal_from_reference(380.0, 34.0, 346.0);
  const double distance = rangefuse::distance_from_size(focal, 34.0, 435.0);
  std::printf("rangefuse %s: distance %.4f cm\n", RANGEFUSE_VERSION_STRING, distance);
  return std::fabs(distance - 302.2529) < 5e-4 ? 0 : 1;
}
