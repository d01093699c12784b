// The gcc side of a fuzz harness: runs LLVMFuzzerTestOneInput over every file of the directories
// (or files) given, as libFuzzer would over its corpus. A harness aborts on a broken invariant, so
// ctest fails on any committed input that breaks one: the corpus, crashes found included, is a
// regression suite of the normal build. Usage: <harness>_replay DIR_OR_FILE...
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_support.hpp"

namespace {
/// The input being run, named by the handler when a harness aborts or crashes on it.
const char* g_current = "";
extern "C" void name_the_input(int sig) {
  const char* prefix = "\nreplay: failed on input ";
  [[maybe_unused]] ssize_t n = ::write(STDERR_FILENO, prefix, std::strlen(prefix));
  n = ::write(STDERR_FILENO, g_current, std::strlen(g_current));
  n = ::write(STDERR_FILENO, "\n", 1);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}
}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
    if (fs::is_directory(arg)) {
      for (const auto& entry : fs::recursive_directory_iterator(arg))
        if (entry.is_regular_file()) inputs.push_back(entry.path());
    } else if (fs::is_regular_file(arg)) {
      inputs.push_back(arg);
    } else {
      std::fprintf(stderr, "%s: no such file or directory\n", argv[i]);
      return 2;
    }
  }
  std::sort(inputs.begin(), inputs.end());
  if (inputs.empty()) {
    std::fprintf(stderr, "no inputs: the corpus is missing\n");
    return 2;
  }
  for (int sig : {SIGABRT, SIGSEGV, SIGFPE, SIGBUS}) std::signal(sig, name_the_input);
  for (const fs::path& path : inputs) {
    std::ifstream in(path, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    g_current = path.c_str();
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("%zu inputs replayed\n", inputs.size());
  return 0;
}
