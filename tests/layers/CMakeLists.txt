# The layers of docs/plugins.md ("Layers"), checked on the #include lines of the source tree: a
# folder that includes a header of a layer above it (or beside it, where the table says so) fails.
stereobench_add_test(layers_test SOURCES layers_test.cc)
target_compile_definitions(layers_test PRIVATE STEREOBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
