#include "stereobench/datasets/synthetic.h"

namespace stereobench {
// The library's name, for version banners.
const char* DatasetsLibraryName() { return "stereobench_datasets"; }
}  // namespace stereobench
