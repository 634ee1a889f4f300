// Fallback driver for run_fuzz.sh when clang's libFuzzer runtime is not installed: runs the same
// LLVMFuzzerTestOneInput over the corpus, then over random and mutated inputs for N seconds
// (no coverage guidance). Built with AddressSanitizer + UBSan.
#include <dirent.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv)
{
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  const std::string dir = argc > 2 ? argv[2] : "corpus";
  std::vector<std::vector<uint8_t>> corpus;
  if (DIR* d = opendir(dir.c_str()))
  {
    while (dirent* e = readdir(d))
    {
      const std::string n = e->d_name;
      if (n == "." || n == "..")
        continue;
      std::ifstream in(dir + "/" + n, std::ios::binary);
      corpus.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    closedir(d);
  }
  for (const auto& c : corpus)
    LLVMFuzzerTestOneInput(c.data(), c.size());
  std::mt19937 rng(static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count()));
  std::uniform_int_distribution<int> byte(0, 255);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  long runs = 0;
  while (std::chrono::steady_clock::now() < end)
  {
    std::vector<uint8_t> in;
    if (!corpus.empty() && runs % 2 == 0)
    {
      in = corpus[static_cast<std::size_t>(runs / 2) % corpus.size()];
      const int flips = 1 + byte(rng) % 4;
      for (int k = 0; k < flips && !in.empty(); ++k)
        in[static_cast<std::size_t>(byte(rng)) % in.size()] = static_cast<uint8_t>(byte(rng));
    }
    else
    {
      const std::size_t n = (runs % 3 == 0) ? static_cast<std::size_t>(byte(rng) % 48) : 13u * (1 + byte(rng) % 8);
      for (std::size_t k = 0; k < n; ++k)
        in.push_back(static_cast<uint8_t>(byte(rng)));
    }
    LLVMFuzzerTestOneInput(in.data(), in.size());
    ++runs;
  }
  std::printf("replayed %zu corpus inputs and %ld random/mutated inputs in %.1f s without a crash\n", corpus.size(),
              runs, seconds);
  return 0;
}
