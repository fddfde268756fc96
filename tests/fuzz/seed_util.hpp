#pragma once
// Helpers of the seed writers (seeds_files.cpp, seeds_models.cpp).
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace trafficloc::fuzz::seed_util {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

inline Bytes read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("seeds: cannot read " + p.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline Bytes text_bytes(const std::string& s) { return Bytes(s.begin(), s.end()); }
inline std::string bytes_text(const Bytes& b) { return std::string(b.begin(), b.end()); }

// The first occurrence of `from` replaced by `to` (the seed generator's own files: it must be there).
inline Bytes replaced(const Bytes& b, const std::string& from, const std::string& to) {
  std::string s = bytes_text(b);
  const std::size_t at = s.find(from);
  if (at == std::string::npos) throw std::runtime_error("seeds: '" + from + "' not found");
  s.replace(at, from.size(), to);
  return text_bytes(s);
}

inline Bytes truncated(Bytes b, std::size_t drop) {
  b.resize(b.size() > drop ? b.size() - drop : 0);
  return b;
}

}  // namespace trafficloc::fuzz::seed_util
