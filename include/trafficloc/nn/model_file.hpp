#pragma once
// The model file: one binary format for trained weights and training checkpoints (layout in
// docs/model_format.md). A fixed prelude, a JSON header (kind, model config, training state,
// tensor table), 64-byte aligned tensor data in fp32 or fp16, and a trailing FNV-1a checksum.
// Reading validates everything against the file length before allocating, so a damaged or
// foreign file gives a one-line trafficloc::Error instead of a crash.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>
#include "trafficloc/core/half.hpp"

#include "trafficloc/nn/module.hpp"
#include "trafficloc/tensor/tensor.hpp"

namespace trafficloc::nn {

struct TensorRecord {
  std::string name;  // full dotted name ("fusion.blocks.0.q.weight")
  tensor::Shape shape;
  std::vector<float> values;  // row-major, numel_of(shape) values
};

enum class Storage : std::uint32_t { f32 = 0, f16 = 1 };

struct ModelFileContents {
  std::string kind;         // "weights", "checkpoint" or "prepared-map" (localize/map_file.hpp)
  std::string config_json;  // the model config (preset and every dimension), JSON text
  std::vector<TensorRecord> tensors;
  std::string state_json;   // checkpoints: step, epoch, RNG states, training config; "" for weights
};

inline constexpr std::uint32_t kModelFormatVersion = 1;

// Atomic: writes path + ".tmp-<pid>" then renames; on failure the old file is untouched and no
// temporary file is left. config_json and state_json must be JSON text or empty.
void write_model_file(const std::string& path, const ModelFileContents& contents, Storage storage);
// Throws trafficloc::Error naming the problem (missing file, bad magic, unsupported version,
// truncation, checksum mismatch, malformed header, inconsistent tensor table). JSON texts come
// back re-serialised (same values, compact formatting).
ModelFileContents read_model_file(const std::string& path);

// Module <-> records: parameters (frozen included) then buffers, by full name.
std::vector<TensorRecord> snapshot(const Module& module);
// Uploads in place into the module's existing tensors. Everything is checked before the first
// upload: a missing tensor, an unexpected extra one or a shape mismatch throws and leaves the
// module unchanged.
void load_weights(Module& module, const std::vector<TensorRecord>& records);

// The pieces of the format, for tools and tests.
std::uint64_t fnv1a64(const void* data, std::size_t bytes, std::uint64_t hash = 14695981039346656037ull);
// IEEE binary16 <-> binary32: trafficloc/core/half.hpp.
using trafficloc::float_to_half;
using trafficloc::half_to_float;
// "[64, 32]", as in the messages.
std::string shape_text(const tensor::Shape& shape);

}  // namespace trafficloc::nn
