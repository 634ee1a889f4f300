// Always-on CI smoke run of the fuzz target: replays the committed corpus and a fixed-seed
// stream of random and mutated inputs through the same decoders (test/fuzz/fuzz_decoders.h).
#include <gtest/gtest.h>

#include <dirent.h>

#include <fstream>
#include <iterator>
#include <random>

#include "../fuzz/fuzz_decoders.h"

namespace
{
std::vector<std::vector<uint8_t>> loadCorpus()
{
  std::vector<std::vector<uint8_t>> out;
  DIR* dir = opendir(FUZZ_CORPUS_DIR);
  if (dir == nullptr)
    return out;
  while (dirent* e = readdir(dir))
  {
    const std::string name = e->d_name;
    if (name == "." || name == "..")
      continue;
    std::ifstream in(std::string(FUZZ_CORPUS_DIR) + "/" + name, std::ios::binary);
    out.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  closedir(dir);
  return out;
}
}  // namespace

TEST(FuzzCorpus, CorpusReplays)
{
  const auto corpus = loadCorpus();
  ASSERT_GE(corpus.size(), 8u) << "corpus missing under " << FUZZ_CORPUS_DIR;
  for (const auto& c : corpus)
    trolley::fuzz::fuzzDecoders(c.data(), c.size());
}

TEST(FuzzCorpus, RandomAndMutatedInputs)
{
  std::mt19937 rng(12345);
  const auto corpus = loadCorpus();
  std::uniform_int_distribution<int> byte(0, 255);
  for (int i = 0; i < 3000; ++i)
  {
    std::vector<uint8_t> in;
    if (!corpus.empty() && i % 2 == 0)
    {
      in = corpus[static_cast<std::size_t>(i / 2) % corpus.size()];
      for (int k = 0; k < 3 && !in.empty(); ++k)
        in[static_cast<std::size_t>(byte(rng)) % in.size()] = static_cast<uint8_t>(byte(rng));
    }
    else
    {
      // mostly multiples of 13 so that many inputs pass the length check
      const std::size_t n = (i % 3 == 0) ? static_cast<std::size_t>(byte(rng) % 40)
                                         : 13u * static_cast<std::size_t>(1 + byte(rng) % 6);
      for (std::size_t k = 0; k < n; ++k)
        in.push_back(static_cast<uint8_t>(byte(rng)));
      if (!in.empty() && i % 5 == 1)
        for (std::size_t k = 0; k < in.size(); k += 13)
          in[k] &= 0xCF;  // valid info bytes
    }
    trolley::fuzz::fuzzDecoders(in.data(), in.size());
  }
  SUCCEED();
}
