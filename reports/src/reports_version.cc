namespace stereobench {
// Keeps the library non-empty before the first table lands.
const char* ReportsLibraryName() { return "stereobench_reports"; }
}  // namespace stereobench
