// Deliberately allocating image: the no-heap check must reject it (test no_heap_check_bites).
#include <cstdlib>

int* volatile g_escape = nullptr;  // the allocations escape, so the compiler cannot elide them

int main() {
  void* volatile p = std::malloc(64);
  std::free(p);
  g_escape = new int(3);
  const int v = *g_escape;
  delete g_escape;
  return v == 3 ? 0 : 1;
}
