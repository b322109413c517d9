namespace stereobench {
// Keeps the library non-empty before the first reader lands.
const char* DatasetsLibraryName() { return "stereobench_datasets"; }
}  // namespace stereobench
