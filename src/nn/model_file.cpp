#include "trafficloc/nn/model_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "trafficloc/core/error.hpp"

namespace trafficloc::nn {
namespace {

using nlohmann::json;
using tensor::DType;

static_assert(std::endian::native == std::endian::little,
              "the model file is little endian and written with plain copies");

constexpr char kMagic[8] = {'T', 'L', 'M', 'O', 'D', 'E', 'L', '\0'};
constexpr std::uint64_t kPrelude = 24;  // magic, version, storage, header length
constexpr std::uint64_t kAlign = 64;
constexpr std::uint64_t kChecksumBytes = 8;

std::uint64_t align_up(std::uint64_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

std::uint64_t storage_bytes(Storage s) { return s == Storage::f16 ? 2 : 4; }

std::string errno_text() { return std::strerror(errno); }

// JSON text or "" (stored as null).
json parse_text(const std::string& text, const char* what, const std::string& path) {
  if (text.empty()) return nullptr;
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    TL_CHECK(false, "model file '" << path << "': " << what << " is not valid JSON (" << e.what() << ")");
  }
  return nullptr;
}

// Writes to a descriptor, hashing what goes into the checksum.
class HashedWriter {
 public:
  HashedWriter(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  void write(const void* data, std::size_t bytes) {
    hash_ = fnv1a64(data, bytes, hash_);
    raw(data, bytes);
  }
  void pad_to(std::uint64_t offset) {
    static const unsigned char zeros[kAlign] = {};
    while (written_ < offset) write(zeros, static_cast<std::size_t>(std::min(offset - written_, kAlign)));
  }
  void raw(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    while (bytes > 0) {
      const ssize_t n = ::write(fd_, p, bytes);
      if (n < 0 && errno == EINTR) continue;
      TL_CHECK(n > 0, "cannot write model file '" << path_ << "': " << errno_text());
      p += n;
      bytes -= static_cast<std::size_t>(n);
      written_ += static_cast<std::uint64_t>(n);
    }
  }
  std::uint64_t hash() const { return hash_; }
  std::uint64_t written() const { return written_; }

 private:
  int fd_;
  std::string path_;
  std::uint64_t hash_ = fnv1a64(nullptr, 0);
  std::uint64_t written_ = 0;
};

std::vector<unsigned char> read_all(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  TL_CHECK(fd >= 0, "cannot open model file '" << path << "': " << errno_text());
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  TL_CHECK(::fstat(fd, &st) == 0, "cannot read model file '" << path << "': " << errno_text());
  TL_CHECK(S_ISREG(st.st_mode), "cannot read model file '" << path << "': not a regular file");
  // The size comes from the file system, so this allocation is as large as the file, no more.
  std::vector<unsigned char> out(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  while (got < out.size()) {
    const ssize_t n = ::read(fd, out.data() + got, out.size() - got);
    if (n < 0 && errno == EINTR) continue;
    TL_CHECK(n >= 0, "cannot read model file '" << path << "': " << errno_text());
    if (n == 0) break;  // shrank while reading
    got += static_cast<std::size_t>(n);
  }
  out.resize(got);
  return out;
}

template <class T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// A non-negative integer field of a JSON object, or a thrown message naming it.
std::uint64_t size_field(const json& obj, const char* key, const std::string& where) {
  const auto it = obj.find(key);
  TL_CHECK(it != obj.end(), where << ": no '" << key << "'");
  TL_CHECK(it->is_number_integer(), where << ": '" << key << "' is not an integer");
  TL_CHECK(it->is_number_unsigned() || it->get<std::int64_t>() >= 0,
           where << ": negative '" << key << "' " << it->get<std::int64_t>());
  return it->get<std::uint64_t>();
}

void upload_values(const Tensor& dst, const std::vector<float>& values) {
  if (values.empty()) return;
  if (dst.dtype() == DType::F32) {
    dst.backend().upload(dst.slice(), values.data(), dst.bytes());
  } else if (dst.dtype() == DType::F64) {
    const std::vector<double> d(values.begin(), values.end());
    dst.backend().upload(dst.slice(), d.data(), dst.bytes());
  } else {
    const std::vector<std::int32_t> d(values.begin(), values.end());
    dst.backend().upload(dst.slice(), d.data(), dst.bytes());
  }
}

}  // namespace

std::string shape_text(const tensor::Shape& s) {
  std::ostringstream os;
  os << "[";
  for (std::size_t i = 0; i < s.size(); ++i) os << (i ? ", " : "") << s[i];
  os << "]";
  return os.str();
}

std::uint64_t fnv1a64(const void* data, std::size_t bytes, std::uint64_t hash) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) {
    hash ^= p[i];
    hash *= 1099511628211ull;
  }
  return hash;
}

void write_model_file(const std::string& path, const ModelFileContents& contents, Storage storage) {
  TL_CHECK(contents.kind == "weights" || contents.kind == "checkpoint" || contents.kind == "prepared-map",
           "model file '" << path << "': kind must be 'weights', 'checkpoint' or 'prepared-map', not '" << contents.kind
                          << "'");
  TL_CHECK(storage == Storage::f32 || storage == Storage::f16,
           "model file '" << path << "': unknown storage " << static_cast<std::uint32_t>(storage));
  const std::uint64_t elem = storage_bytes(storage);

  json table = json::array();
  std::unordered_set<std::string> names;
  std::vector<std::uint64_t> offsets;
  std::uint64_t data_bytes = 0;
  for (const TensorRecord& r : contents.tensors) {
    TL_CHECK(!r.name.empty(), "model file '" << path << "': a tensor without a name");
    TL_CHECK(names.insert(r.name).second, "model file '" << path << "': duplicate tensor '" << r.name << "'");
    for (int64_t d : r.shape)
      TL_CHECK(d >= 0, "model file '" << path << "': tensor '" << r.name << "' has shape " << shape_text(r.shape));
    const auto numel = static_cast<std::uint64_t>(tensor::numel_of(r.shape));
    TL_CHECK(r.values.size() == numel, "model file '" << path << "': tensor '" << r.name << "' of shape "
                                                      << shape_text(r.shape) << " has " << r.values.size()
                                                      << " values");
    table.push_back({{"name", r.name}, {"shape", r.shape}, {"offset", data_bytes}, {"bytes", numel * elem}});
    offsets.push_back(data_bytes);
    data_bytes = align_up(data_bytes + numel * elem);
  }
  std::string header;
  try {
    header = json{{"kind", contents.kind},
                  {"config", parse_text(contents.config_json, "config_json", path)},
                  {"state", parse_text(contents.state_json, "state_json", path)},
                  {"data_bytes", data_bytes},
                  {"tensors", std::move(table)}}
                 .dump();
  } catch (const json::exception& e) {  // e.g. a name that is not UTF-8
    TL_CHECK(false, "model file '" << path << "': cannot write the header (" << e.what() << ")");
  }

  // Write a temporary file next to the target and rename it over: readers see the old file or
  // the complete new one, never a partial write.
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  TL_CHECK(fd >= 0, "cannot create model file '" << tmp << "': " << errno_text());
  bool open = true;
  try {
    HashedWriter out(fd, tmp);
    const auto version = kModelFormatVersion;
    const auto code = static_cast<std::uint32_t>(storage);
    const auto header_bytes = static_cast<std::uint64_t>(header.size());
    out.write(kMagic, sizeof kMagic);
    out.write(&version, 4);
    out.write(&code, 4);
    out.write(&header_bytes, 8);
    out.write(header.data(), header.size());
    const std::uint64_t data_start = align_up(out.written());
    out.pad_to(data_start);
    std::vector<std::uint16_t> halves;
    for (std::size_t i = 0; i < contents.tensors.size(); ++i) {
      const TensorRecord& r = contents.tensors[i];
      out.pad_to(data_start + offsets[i]);
      if (storage == Storage::f32) {
        out.write(r.values.data(), r.values.size() * sizeof(float));
      } else {
        halves.resize(r.values.size());
        for (std::size_t k = 0; k < halves.size(); ++k) halves[k] = float_to_half(r.values[k]);
        out.write(halves.data(), halves.size() * sizeof(std::uint16_t));
      }
    }
    out.pad_to(data_start + data_bytes);
    const std::uint64_t checksum = out.hash();
    out.raw(&checksum, sizeof checksum);
    TL_CHECK(::fsync(fd) == 0, "cannot write model file '" << tmp << "': " << errno_text());
    open = false;
    TL_CHECK(::close(fd) == 0, "cannot write model file '" << tmp << "': " << errno_text());
  } catch (...) {
    if (open) ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = errno_text();
    ::unlink(tmp.c_str());
    TL_CHECK(false, "cannot replace model file '" << path << "': " << why);
  }
}

ModelFileContents read_model_file(const std::string& path) {
  const std::vector<unsigned char> file = read_all(path);
  const std::string where = "model file '" + path + "'";
  const auto size = static_cast<std::uint64_t>(file.size());
  const unsigned char* p = file.data();
  if (size < kPrelude) {
    TL_CHECK(size > 0 && std::memcmp(p, kMagic, std::min<std::size_t>(file.size(), sizeof kMagic)) != 0,
             where << ": truncated: expected at least " << kPrelude << " bytes, file has " << size);
    TL_CHECK(false, where << ": not a trafficloc model file (bad magic)");
  }
  TL_CHECK(std::memcmp(p, kMagic, sizeof kMagic) == 0, where << ": not a trafficloc model file (bad magic)");
  const auto version = load<std::uint32_t>(p + 8);
  TL_CHECK(version == kModelFormatVersion, where << ": unsupported format version " << version
                                                 << " (this build reads version " << kModelFormatVersion << ")");
  const auto code = load<std::uint32_t>(p + 12);
  const auto header_bytes = load<std::uint64_t>(p + 16);
  TL_CHECK(header_bytes <= size, where << ": truncated or corrupted: header length " << header_bytes
                                      << ", file has " << size << " bytes");
  TL_CHECK(header_bytes <= size - kPrelude, where << ": truncated: expected at least " << kPrelude + header_bytes
                                                  << " bytes, file has " << size);
  // Whether the trailing checksum matches everything before it (the file as written).
  const auto intact = [&] {
    if (size < kPrelude + kChecksumBytes) return false;
    return fnv1a64(p, file.size() - kChecksumBytes) == load<std::uint64_t>(p + size - kChecksumBytes);
  };
  const std::string corrupted = ": checksum mismatch (file corrupted)";

  json header;
  try {
    header = json::parse(p + kPrelude, p + kPrelude + header_bytes);
  } catch (const json::exception& e) {
    TL_CHECK(intact(), where << corrupted);
    TL_CHECK(false, where << ": malformed JSON header (" << e.what() << ")");
  }
  try {
    TL_CHECK(header.is_object(), where << ": malformed JSON header (not an object)");
    const std::uint64_t data_bytes = size_field(header, "data_bytes", where + ": malformed JSON header");
    TL_CHECK(data_bytes <= std::numeric_limits<std::uint64_t>::max() / 2,
             where << ": malformed JSON header: 'data_bytes' " << data_bytes << " is out of range");
    const std::uint64_t data_start = align_up(kPrelude + header_bytes);
    const std::uint64_t expected = data_start + data_bytes + kChecksumBytes;
    TL_CHECK(size >= expected, where << ": truncated: expected " << expected << " bytes, file has " << size);
    if (size > expected) {  // a complete file followed by something else, or a damaged header
      const bool complete = fnv1a64(p, static_cast<std::size_t>(expected - kChecksumBytes)) ==
                            load<std::uint64_t>(p + expected - kChecksumBytes);
      TL_CHECK(!complete, where << ": " << size - expected << " unexpected bytes after the data (expected "
                                << expected << " bytes, file has " << size << ")");
    }
    TL_CHECK(intact(), where << corrupted);
    TL_CHECK(code <= 1, where << ": unknown storage code " << code << " (0 = f32, 1 = f16)");
    const auto storage = static_cast<Storage>(code);
    const std::uint64_t elem = storage_bytes(storage);

    const std::string bad_header = where + ": malformed JSON header";
    ModelFileContents out;
    const auto kind = header.find("kind");
    TL_CHECK(kind != header.end() && kind->is_string(), bad_header << ": no 'kind' string");
    out.kind = kind->get<std::string>();
    for (auto [key, text] : {std::pair{"config", &out.config_json}, std::pair{"state", &out.state_json}}) {
      const auto it = header.find(key);
      if (it != header.end() && !it->is_null()) *text = it->dump();
    }
    const auto tensors = header.find("tensors");
    TL_CHECK(tensors != header.end() && tensors->is_array(), bad_header << ": no 'tensors' array");

    const std::string bad_table = where + ": tensor table inconsistent";
    std::unordered_set<std::string> names;
    for (std::size_t i = 0; i < tensors->size(); ++i) {
      const json& t = (*tensors)[i];
      TL_CHECK(t.is_object(), bad_table << ": entry " << i << " is not an object");
      const auto name = t.find("name");
      TL_CHECK(name != t.end() && name->is_string() && !name->get<std::string>().empty(),
               bad_table << ": entry " << i << " has no name");
      TensorRecord r;
      r.name = name->get<std::string>();
      const std::string at = bad_table + ": tensor '" + r.name + "'";
      TL_CHECK(names.insert(r.name).second, bad_table << ": duplicate tensor name '" << r.name << "'");
      const auto shape = t.find("shape");
      TL_CHECK(shape != t.end() && shape->is_array(), at << " has no shape");
      // Count elements with overflow checks: the product must fit the data section.
      std::uint64_t numel = 1;
      for (const json& d : *shape) {
        TL_CHECK(d.is_number_integer(), at << ": shape " << shape->dump() << " is not a list of integers");
        TL_CHECK(d.is_number_unsigned() || d.get<std::int64_t>() >= 0,
                 at << ": negative dimension in shape " << shape->dump());
        const auto n = d.get<std::uint64_t>();
        TL_CHECK(n <= static_cast<std::uint64_t>(std::numeric_limits<int64_t>::max()),
                 at << ": dimension " << n << " out of range");
        TL_CHECK(n == 0 || numel <= data_bytes / elem / n,
                 at << ": shape " << shape->dump() << " does not fit the " << data_bytes << "-byte data section");
        numel *= n;
        r.shape.push_back(static_cast<int64_t>(n));
      }
      const std::uint64_t offset = size_field(t, "offset", at);
      const std::uint64_t bytes = size_field(t, "bytes", at);
      TL_CHECK(bytes == numel * elem, at << ": " << bytes << " bytes for shape " << shape_text(r.shape) << " (expected "
                                          << numel * elem << ")");
      TL_CHECK(offset <= data_bytes && bytes <= data_bytes - offset,
               at << ": " << bytes << " bytes at offset " << offset << " lie outside the " << data_bytes
                  << "-byte data section");
      const unsigned char* src = p + data_start + offset;
      r.values.resize(static_cast<std::size_t>(numel));
      if (storage == Storage::f32) {
        if (numel) std::memcpy(r.values.data(), src, static_cast<std::size_t>(bytes));
      } else {
        for (std::size_t k = 0; k < r.values.size(); ++k)
          r.values[k] = half_to_float(load<std::uint16_t>(src + 2 * k));
      }
      out.tensors.push_back(std::move(r));
    }
    return out;
  } catch (const json::exception& e) {  // a type the checks above did not expect
    TL_CHECK(false, where << ": malformed JSON header (" << e.what() << ")");
  }
  return {};
}

std::vector<TensorRecord> snapshot(const Module& module) {
  std::vector<Module::Named> named = module.named_parameters();
  for (Module::Named& b : module.named_buffers()) named.push_back(std::move(b));
  std::vector<TensorRecord> out;
  out.reserve(named.size());
  for (const Module::Named& n : named) {
    const Tensor& t = *n.tensor;
    TL_CHECK(t.defined(), "snapshot: tensor '" << n.name << "' is not defined");
    TensorRecord r{n.name, t.shape(), {}};
    if (t.dtype() == DType::I32) {
      for (std::int32_t v : t.to_host_i32()) {
        TL_CHECK(v >= -(1 << 24) && v <= (1 << 24), "snapshot: i32 tensor '" << n.name << "' holds " << v
                                                                              << ", not exact as a float");
        r.values.push_back(static_cast<float>(v));
      }
    } else {
      r.values = t.to_host();
    }
    out.push_back(std::move(r));
  }
  return out;
}

void load_weights(Module& module, const std::vector<TensorRecord>& records) {
  std::unordered_map<std::string, const TensorRecord*> by_name;
  for (const TensorRecord& r : records) {
    TL_CHECK(by_name.emplace(r.name, &r).second, "weights: duplicate tensor '" << r.name << "'");
    TL_CHECK(r.values.size() == static_cast<std::size_t>(tensor::numel_of(r.shape)),
             "tensor '" << r.name << "': shape " << shape_text(r.shape) << " with " << r.values.size() << " values");
  }
  std::vector<Module::Named> named = module.named_parameters();
  for (Module::Named& b : module.named_buffers()) named.push_back(std::move(b));
  // Check everything first so that a file that does not fit leaves the module as it was.
  std::unordered_set<std::string> wanted;
  for (const Module::Named& n : named) {
    wanted.insert(n.name);
    const auto it = by_name.find(n.name);
    TL_CHECK(it != by_name.end(), "weights: missing tensor '" << n.name << "'");
    TL_CHECK(n.tensor->defined() && it->second->shape == n.tensor->shape(),
             "tensor '" << n.name << "': file has " << shape_text(it->second->shape) << ", model wants "
                        << shape_text(n.tensor->shape()));
  }
  for (const TensorRecord& r : records)
    TL_CHECK(wanted.count(r.name), "weights: unexpected tensor '" << r.name << "' (not in the model)");
  for (const Module::Named& n : named) upload_values(*n.tensor, by_name.at(n.name)->values);
}

}  // namespace trafficloc::nn
