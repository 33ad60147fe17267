// Replays inputs through a harness's LLVMFuzzerTestOneInput with the normal
// compiler: every file named on the command line, or found (recursively) in a
// directory named there (a path that does not exist is skipped). Exits 1
// when an exception escapes the entry point, naming the input; a crash ends
// the process with a signal. CTest runs it on
// tests/fuzz/corpus/<harness> and tests/fuzz/reproducers/<harness>.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  std::vector<std::filesystem::path> files;
  for (int a = 1; a < argc; ++a) {
    const std::filesystem::path p(argv[a]);
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::recursive_directory_iterator(p)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
    } else if (std::filesystem::is_regular_file(p)) {
      files.push_back(p);
    } else if (!std::filesystem::exists(p)) {
      // A harness without reproducers yet has no directory for them.
      std::cerr << "replay: " << p.string() << ": not present, skipped\n";
    } else {
      std::cerr << "replay: " << p.string() << ": not a file or directory\n";
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::cerr << "replay: no inputs\n";
    return 2;
  }
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      std::cerr << "replay: " << f.string() << ": undocumented exception escaped: " << e.what() << '\n';
      return 1;
    } catch (...) {
      std::cerr << "replay: " << f.string() << ": undocumented non-standard exception escaped\n";
      return 1;
    }
  }
  std::cout << "replay: " << files.size() << " inputs, no undocumented exception\n";
  return 0;
}
