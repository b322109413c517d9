// Test helper for the memory limit of compare's child processes: allocates and touches the number
// of megabytes given as its argument, then exits 0. Under a smaller RLIMIT_AS the allocation
// throws std::bad_alloc, which terminates the program with that name on stderr.
#include <cstdlib>
#include <cstring>
#include <memory>

int main(int argc, char** argv) {
  const size_t mb = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 1;
  std::unique_ptr<char[]> block(new char[mb << 20]);
  std::memset(block.get(), 1, mb << 20);
  return block[mb] == 1 ? 0 : 1;
}
