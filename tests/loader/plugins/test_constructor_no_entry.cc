// A shared library with a constructor that runs when the library is loaded, and no stereobench
// entry point: the loader must refuse it from its ELF headers, without loading it (the
// constructor's mark stays unset).
#include <cstdlib>

__attribute__((constructor)) static void MarkLoaded() {
  ::setenv("SB_TEST_CONSTRUCTOR_RAN", "1", 1);
}

extern "C" __attribute__((visibility("default"))) int another_library_function(void) { return 7; }
