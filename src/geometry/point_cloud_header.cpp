#include "point_cloud_header.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "trafficloc/core/error.hpp"

namespace trafficloc {

namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 16;

// Reads text lines until `last_key` starts a line (returned with the byte offset after it).
struct HeaderText {
  std::vector<std::string> lines;
  std::size_t end = 0;  // offset of the first byte after the header
};

HeaderText read_header(const std::string& path, const std::string& what, const std::string& last_key) {
  std::ifstream in(path, std::ios::binary);
  TL_CHECK(in, what << " '" << path << "': cannot open the file");
  HeaderText h;
  std::string line;
  while (h.end < kMaxHeaderBytes && std::getline(in, line)) {
    h.end += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (unsigned char c : line)
      TL_CHECK(c == '\t' || (c >= 32 && c < 127), what << " '" << path << "': not a text header (binary bytes before the data)");
    h.lines.push_back(line);
    if (line.rfind(last_key, 0) == 0) return h;
  }
  throw Error(what + " '" + path + "': no '" + last_key + "' line ends the header");
}

std::vector<std::string> words(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> out;
  for (std::string w; s >> w;) out.push_back(w);
  return out;
}

std::uint64_t positive_integer(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  unsigned long long v = 0;
  try {
    v = std::stoull(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  TL_CHECK(used == text.size() && !text.empty() && text[0] != '-', what << " is not a non-negative integer: '" << text << "'");
  return v;
}

}  // namespace

void check_pcd_header(const std::string& path) {
  const std::string what = "point cloud";
  const HeaderText h = read_header(path, what, "DATA");
  std::map<std::string, std::vector<std::string>> keys;
  for (const std::string& line : h.lines) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> w = words(line);
    // PCL's reader crashes on a line of blanks (an empty line it skips).
    TL_CHECK(!w.empty(), what << " '" << path << "': a line of blanks in the PCD header");
    const std::string key = w.front();
    // PCL's reader crashes on some lines it does not know: hand it only the keywords of the format.
    static const char* const known[] = {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    TL_CHECK(std::find(std::begin(known), std::end(known), key) != std::end(known),
             what << " '" << path << "': unknown PCD header line '" << line.substr(0, 40) << "'");
    w.erase(w.begin());
    keys[key] = w;
  }
  auto need = [&](const char* key) -> const std::vector<std::string>& {
    const auto it = keys.find(key);
    TL_CHECK(it != keys.end() && !it->second.empty(), what << " '" << path << "': the PCD header has no " << key);
    return it->second;
  };
  const auto& fields = need("FIELDS");
  const auto& sizes = need("SIZE");
  const auto& types = need("TYPE");
  TL_CHECK(sizes.size() == fields.size() && types.size() == fields.size(),
           what << " '" << path << "': the PCD header has " << fields.size() << " FIELDS but " << sizes.size() << " SIZE and "
                << types.size() << " TYPE entries");
  std::vector<std::string> counts(fields.size(), "1");
  if (keys.count("COUNT")) counts = keys["COUNT"];
  TL_CHECK(counts.size() == fields.size(), what << " '" << path << "': COUNT has " << counts.size() << " entries for "
                                                 << fields.size() << " FIELDS");
  std::uint64_t point_bytes = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::uint64_t size = positive_integer(sizes[i], "SIZE"), count = positive_integer(counts[i], "COUNT");
    TL_CHECK(size == 1 || size == 2 || size == 4 || size == 8, what << " '" << path << "': field '" << fields[i] << "' has SIZE " << size);
    TL_CHECK(types[i] == "F" || types[i] == "I" || types[i] == "U",
             what << " '" << path << "': field '" << fields[i] << "' has TYPE '" << types[i] << "' (F, I or U)");
    TL_CHECK(types[i] != "F" || size == 4 || size == 8, what << " '" << path << "': float field '" << fields[i] << "' of SIZE " << size);
    TL_CHECK(count >= 1 && count <= 4096, what << " '" << path << "': field '" << fields[i] << "' has COUNT " << count);
    point_bytes += size * count;
  }
  const std::uint64_t width = positive_integer(need("WIDTH").front(), "WIDTH");
  const std::uint64_t height = keys.count("HEIGHT") ? positive_integer(need("HEIGHT").front(), "HEIGHT") : 1;
  // PCL keeps width, height and the point count in 32 bits.
  TL_CHECK(width > 0 && height > 0 && width < (1ull << 32) && height < (1ull << 32) && width * height < (1ull << 32),
           what << " '" << path << "': WIDTH " << width << " x HEIGHT " << height << " is not a point count");
  const std::uint64_t points = width * height;
  if (keys.count("POINTS"))
    TL_CHECK(positive_integer(need("POINTS").front(), "POINTS") == points,
             what << " '" << path << "': POINTS " << need("POINTS").front() << " differs from WIDTH x HEIGHT = " << points);
  const std::string data = need("DATA").front();
  const std::uint64_t file_bytes = std::filesystem::file_size(path);
  const std::uint64_t rest = file_bytes > h.end ? file_bytes - h.end : 0;
  if (data == "binary") {
    TL_CHECK(rest >= points * point_bytes, what << " '" << path << "': truncated: " << points << " points of " << point_bytes
                                                << " bytes need " << points * point_bytes << " bytes of data, the file has " << rest);
  } else if (data == "binary_compressed") {
    TL_CHECK(rest >= 8, what << " '" << path << "': truncated: no compressed data sizes");
    std::ifstream in(path, std::ios::binary);
    in.seekg(std::streamoff(h.end));
    std::uint32_t sizes2[2] = {0, 0};
    in.read(reinterpret_cast<char*>(sizes2), 8);
    TL_CHECK(sizes2[0] <= rest - 8, what << " '" << path << "': truncated: " << sizes2[0] << " compressed bytes announced, "
                                          << rest - 8 << " present");
    TL_CHECK(sizes2[1] == points * point_bytes, what << " '" << path << "': the compressed data holds " << sizes2[1]
                                                    << " bytes, " << points << " points need " << points * point_bytes);
  } else {
    TL_CHECK(data == "ascii", what << " '" << path << "': DATA '" << data << "' (ascii, binary or binary_compressed)");
    TL_CHECK(rest >= points * fields.size(), what << " '" << path << "': truncated: " << points << " points announced, "
                                                  << rest << " bytes of text data");
  }
}

void check_ply_header(const std::string& path) {
  const std::string what = "point cloud";
  {
    std::ifstream in(path, std::ios::binary);
    char magic[4] = {0, 0, 0, 0};
    in.read(magic, 4);
    TL_CHECK(in && std::string(magic, 3) == "ply" && (magic[3] == '\n' || magic[3] == '\r'),
             what << " '" << path << "': not a PLY file (no 'ply' magic)");
  }
  const HeaderText h = read_header(path, what, "end_header");
  std::string format;
  std::uint64_t vertices = 0, vertex_bytes = 0;
  bool in_vertex = false, seen_vertex = false, fixed_size = true, vertex_first = true, saw_element = false;
  auto type_bytes = [](const std::string& t) -> std::uint64_t {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
  };
  for (const std::string& line : h.lines) {
    const std::vector<std::string> w = words(line);
    if (w.empty()) continue;
    if (w[0] == "format") {
      TL_CHECK(w.size() == 3, what << " '" << path << "': malformed format line");
      format = w[1];
    } else if (w[0] == "element") {
      TL_CHECK(w.size() == 3, what << " '" << path << "': malformed element line");
      in_vertex = w[1] == "vertex";
      if (in_vertex) {
        seen_vertex = true;
        vertex_first = !saw_element;
        vertices = positive_integer(w[2], "the vertex count");
      }
      saw_element = true;
    } else if (w[0] == "property" && in_vertex) {
      TL_CHECK(w.size() >= 3, what << " '" << path << "': malformed property line");
      if (w[1] == "list") fixed_size = false;
      else {
        const std::uint64_t b = type_bytes(w[1]);
        TL_CHECK(b > 0, what << " '" << path << "': unknown property type '" << w[1] << "'");
        vertex_bytes += b;
      }
    }
  }
  TL_CHECK(format == "ascii" || format == "binary_little_endian" || format == "binary_big_endian",
           what << " '" << path << "': PLY format '" << format << "' (ascii or binary)");
  TL_CHECK(seen_vertex && vertices > 0, what << " '" << path << "': the PLY file has no vertices");
  TL_CHECK(vertices < (1ull << 32), what << " '" << path << "': " << vertices << " vertices is not a point count");
  const std::uint64_t file_bytes = std::filesystem::file_size(path);
  const std::uint64_t rest = file_bytes > h.end ? file_bytes - h.end : 0;
  if (format != "ascii" && fixed_size && vertex_first)
    TL_CHECK(rest >= vertices * vertex_bytes, what << " '" << path << "': truncated: " << vertices << " vertices need "
                                                   << vertices * vertex_bytes << " bytes, the file has " << rest);
  if (format == "ascii") TL_CHECK(rest >= vertices, what << " '" << path << "': truncated: " << vertices << " vertices announced");
}

}  // namespace trafficloc
