// A shared library that references the stereobench entry point without defining it (linked
// without --no-undefined): its dynamic symbol table names the symbol, undefined.
extern "C" const void* stereobench_plugin_v1(void);

extern "C" __attribute__((visibility("default"))) int calls_the_entry(void) {
  return stereobench_plugin_v1() != nullptr;
}
