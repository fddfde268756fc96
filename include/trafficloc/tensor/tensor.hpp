#pragma once
// Tensor: a shape and row-major storage on one backend (Vulkan device or CPU). Views for
// reshape and leading-dimension slicing share storage. fp32 is the working precision; fp64
// exists on the CPU backend only (finite-difference checks), int32 holds indices, fp16 is a
// storage format for inference on Vulkan devices with 16-bit storage buffers (kernels read it,
// compute in fp32 and round their outputs to it).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "trafficloc/core/backend.hpp"

namespace trafficloc::tensor {

enum class DType : uint8_t { F32, F64, I32, F16 };
std::size_t element_size(DType d);
const char* to_string(DType d);

using Shape = std::vector<int64_t>;
int64_t numel_of(const Shape& s);
std::string to_string(const Shape& s);

struct AutogradMeta;

class Tensor {
 public:
  Tensor() = default;

  static Tensor empty(Backend& backend, Shape shape, DType dtype = DType::F32);
  static Tensor zeros(Backend& backend, Shape shape, DType dtype = DType::F32);
  static Tensor full(Backend& backend, Shape shape, double value, DType dtype = DType::F32);
  static Tensor from_host(Backend& backend, Shape shape, std::span<const float> values);
  static Tensor from_host(Backend& backend, Shape shape, std::span<const double> values);
  static Tensor from_host(Backend& backend, Shape shape, std::span<const int32_t> values);
  // Values converted to `dtype` (F32, F64 or F16) on upload.
  static Tensor from_host_as(Backend& backend, Shape shape, std::span<const double> values,
                             DType dtype);
  static Tensor from_host_as(Backend& backend, Shape shape, std::span<const float> values, DType dtype);

  // Waits for queued work and downloads. to_host converts F64 and F16 to float.
  std::vector<float> to_host() const;
  std::vector<double> to_host_f64() const;
  std::vector<int32_t> to_host_i32() const;
  // A copy on another backend and/or in another real dtype (no autograd).
  Tensor to(Backend& backend, DType dtype) const;
  Tensor to(Backend& backend) const { return to(backend, dtype_); }
  Tensor clone() const { return to(backend(), dtype_); }

  bool defined() const { return static_cast<bool>(buffer_); }
  const Shape& shape() const { return shape_; }
  int rank() const { return static_cast<int>(shape_.size()); }
  int64_t dim(int axis) const;  // negative counts from the end
  int64_t numel() const { return numel_of(shape_); }
  DType dtype() const { return dtype_; }
  std::size_t element_bytes() const { return element_size(dtype_); }
  std::size_t bytes() const { return static_cast<std::size_t>(numel()) * element_bytes(); }
  Backend& backend() const;
  const BufferPtr& buffer() const { return buffer_; }
  int64_t offset() const { return offset_; }  // elements into buffer()
  BufferSlice slice() const { return BufferSlice(buffer_, static_cast<std::size_t>(offset_) * element_bytes()); }

  // Views sharing storage, outside autograd (tensor::reshape / slice_rows record themselves).
  Tensor view(Shape shape) const;  // one dimension may be -1
  Tensor rows(int64_t begin, int64_t end) const;  // slice along dimension 0

  // Autograd. requires_grad_(true) makes this a leaf whose gradient backward() accumulates.
  bool requires_grad() const { return static_cast<bool>(meta_); }
  Tensor& requires_grad_(bool on = true);
  Tensor grad() const;
  void zero_grad();
  const std::shared_ptr<AutogradMeta>& autograd_meta() const { return meta_; }
  void set_autograd_meta(std::shared_ptr<AutogradMeta> m) { meta_ = std::move(m); }
  // Same storage and shape, without autograd history.
  Tensor detach() const;

 private:
  static Tensor empty_for_upload(Backend& backend, Shape shape, DType dtype);
  BufferPtr buffer_;
  Shape shape_;
  int64_t offset_ = 0;
  DType dtype_ = DType::F32;
  std::shared_ptr<AutogradMeta> meta_;
};

}  // namespace trafficloc::tensor
