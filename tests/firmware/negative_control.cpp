// Deliberately uses the heap and throws: check_firmware.cmake must reject it.
#include <cstdlib>
#include <new>

int* rangefuse_negative_control(int n) {
  int* p = static_cast<int*>(std::malloc(sizeof(int) * static_cast<unsigned>(n)));
  if (p == nullptr) throw std::bad_alloc();
  return new int[static_cast<unsigned>(n)];
}
