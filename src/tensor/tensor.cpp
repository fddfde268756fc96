#include "trafficloc/tensor/tensor.hpp"

#include <algorithm>
#include <cstring>
#include <sstream>

#include "kernels.hpp"
#include "trafficloc/core/error.hpp"
#include "trafficloc/core/half.hpp"
#include "trafficloc/tensor/arena.hpp"
#include "trafficloc/tensor/autograd.hpp"

namespace trafficloc::tensor {

std::size_t element_size(DType d) { return d == DType::F64 ? 8 : d == DType::F16 ? 2 : 4; }

const char* to_string(DType d) {
  switch (d) {
    case DType::F32: return "f32";
    case DType::F64: return "f64";
    case DType::I32: return "i32";
    case DType::F16:
      return "f16";
  }
  return "?";
}

int64_t numel_of(const Shape& s) {
  int64_t n = 1;
  for (int64_t d : s) n *= d;
  return n;
}

std::string to_string(const Shape& s) {
  std::ostringstream os;
  os << "(";
  for (std::size_t i = 0; i < s.size(); ++i) os << (i ? ", " : "") << s[i];
  os << ")";
  return os.str();
}

namespace {
void check_shape(const Shape& shape) {
  for (int64_t d : shape) TL_CHECK(d >= 0, "tensor: negative dimension in shape " << to_string(shape));
}

void check_storage(const Backend& backend, DType dtype) {
  TL_CHECK(dtype != DType::F64 || backend.kind() == BackendKind::CPU,
           "tensor: f64 storage exists on the CPU backend only");
  TL_CHECK(dtype != DType::F16 || backend.supports_f16_storage(),
           "tensor: f16 storage needs a Vulkan device with 16-bit storage buffers (storageBuffer16BitAccess), "
           "not "
               << backend.name());
}
}  // namespace

// Uploads go to fresh buffers, not the arena: a recycled buffer may still be read by queued
// work, and writing it from the host would have to wait for that work.
Tensor Tensor::empty_for_upload(Backend& backend, Shape shape, DType dtype) {
  check_shape(shape);
  check_storage(backend, dtype);
  Tensor t;
  t.shape_ = std::move(shape);
  t.dtype_ = dtype;
  t.buffer_ = backend.allocate(std::max<std::size_t>(t.bytes(), 16));
  return t;
}

Tensor Tensor::empty(Backend& backend, Shape shape, DType dtype) {
  check_shape(shape);
  check_storage(backend, dtype);
  Tensor t;
  t.shape_ = std::move(shape);
  t.dtype_ = dtype;
  // At least one element so that every tensor has a buffer to bind.
  t.buffer_ = Arena::allocate(backend, std::max<std::size_t>(t.bytes(), 16));
  return t;
}

Tensor Tensor::zeros(Backend& backend, Shape shape, DType dtype) {
  return full(backend, std::move(shape), 0.0, dtype);
}

Tensor Tensor::full(Backend& backend, Shape shape, double value, DType dtype) {
  Tensor t = empty(backend, std::move(shape), dtype);
  if (t.numel() > 0) detail::kernels_for(t).fill(t, value);
  return t;
}

Tensor Tensor::from_host(Backend& backend, Shape shape, std::span<const float> values) {
  Tensor t = empty_for_upload(backend, std::move(shape), DType::F32);
  TL_CHECK(static_cast<int64_t>(values.size()) == t.numel(),
           "tensor: " << values.size() << " values for shape " << to_string(t.shape_));
  if (!values.empty()) backend.upload(t.slice(), values.data(), t.bytes());
  return t;
}

Tensor Tensor::from_host(Backend& backend, Shape shape, std::span<const double> values) {
  Tensor t = empty_for_upload(backend, std::move(shape), DType::F64);
  TL_CHECK(static_cast<int64_t>(values.size()) == t.numel(),
           "tensor: " << values.size() << " values for shape " << to_string(t.shape_));
  if (!values.empty()) backend.upload(t.slice(), values.data(), t.bytes());
  return t;
}

Tensor Tensor::from_host(Backend& backend, Shape shape, std::span<const int32_t> values) {
  Tensor t = empty_for_upload(backend, std::move(shape), DType::I32);
  TL_CHECK(static_cast<int64_t>(values.size()) == t.numel(),
           "tensor: " << values.size() << " values for shape " << to_string(t.shape_));
  if (!values.empty()) backend.upload(t.slice(), values.data(), t.bytes());
  return t;
}

Tensor Tensor::from_host_as(Backend& backend, Shape shape, std::span<const double> values,
                            DType dtype) {
  if (dtype == DType::F64) return from_host(backend, std::move(shape), values);
  std::vector<float> f(values.begin(), values.end());
  return from_host_as(backend, std::move(shape), std::span<const float>(f), dtype);
}

Tensor Tensor::from_host_as(Backend& backend, Shape shape, std::span<const float> values, DType dtype) {
  if (dtype == DType::F32) return from_host(backend, std::move(shape), values);
  if (dtype == DType::F64) {
    std::vector<double> d(values.begin(), values.end());
    return from_host(backend, std::move(shape), std::span<const double>(d));
  }
  TL_CHECK(dtype == DType::F16, "tensor: from_host_as wants a real dtype, not " << to_string(dtype));
  Tensor t = empty_for_upload(backend, std::move(shape), DType::F16);
  TL_CHECK(static_cast<int64_t>(values.size()) == t.numel(),
           "tensor: " << values.size() << " values for shape " << to_string(t.shape_));
  std::vector<std::uint16_t> halves(values.size());
  floats_to_halves(values, halves);
  if (!values.empty()) backend.upload(t.slice(), halves.data(), t.bytes());
  return t;
}

std::vector<float> Tensor::to_host() const {
  TL_CHECK(defined(), "tensor: to_host on an undefined tensor");
  if (dtype_ == DType::F64) {
    std::vector<double> d = to_host_f64();
    return std::vector<float>(d.begin(), d.end());
  }
  std::vector<float> out(static_cast<std::size_t>(numel()));
  if (dtype_ == DType::F16) {
    std::vector<std::uint16_t> halves(out.size());
    if (!out.empty()) backend().download(slice(), halves.data(), bytes());
    halves_to_floats(halves, out);
    return out;
  }
  TL_CHECK(dtype_ == DType::F32, "tensor: to_host on an " << to_string(dtype_) << " tensor");
  if (!out.empty()) backend().download(slice(), out.data(), bytes());
  return out;
}

std::vector<double> Tensor::to_host_f64() const {
  TL_CHECK(defined(), "tensor: to_host_f64 on an undefined tensor");
  if (dtype_ == DType::F32 || dtype_ == DType::F16) {
    std::vector<float> f = to_host();
    return std::vector<double>(f.begin(), f.end());
  }
  TL_CHECK(dtype_ == DType::F64, "tensor: to_host_f64 on an " << to_string(dtype_) << " tensor");
  std::vector<double> out(static_cast<std::size_t>(numel()));
  if (!out.empty()) backend().download(slice(), out.data(), bytes());
  return out;
}

std::vector<int32_t> Tensor::to_host_i32() const {
  TL_CHECK(defined() && dtype_ == DType::I32, "tensor: to_host_i32 wants an i32 tensor");
  std::vector<int32_t> out(static_cast<std::size_t>(numel()));
  if (!out.empty()) backend().download(slice(), out.data(), bytes());
  return out;
}

Tensor Tensor::to(Backend& target, DType dtype) const {
  TL_CHECK(defined(), "tensor: to() on an undefined tensor");
  if (dtype_ == DType::I32) {
    TL_CHECK(dtype == DType::I32, "tensor: i32 converts only to i32");
    std::vector<int32_t> v = to_host_i32();
    return from_host(target, shape_, std::span<const int32_t>(v));
  }
  if (dtype_ == DType::F64 || dtype == DType::F64) {
    std::vector<double> v = to_host_f64();
    return from_host_as(target, shape_, v, dtype);
  }
  std::vector<float> v = to_host();
  return from_host_as(target, shape_, std::span<const float>(v), dtype);
}

int64_t Tensor::dim(int axis) const {
  const int a = detail::normalize_axis(axis, rank());
  return shape_[static_cast<std::size_t>(a)];
}

Backend& Tensor::backend() const {
  TL_CHECK(defined(), "tensor: undefined tensor has no backend");
  return buffer_->backend();
}

Tensor Tensor::view(Shape shape) const {
  TL_CHECK(defined(), "tensor: view of an undefined tensor");
  int64_t known = 1;
  int infer = -1;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (shape[i] == -1) {
      TL_CHECK(infer < 0, "tensor: view " << to_string(shape) << " has two -1 dimensions");
      infer = static_cast<int>(i);
    } else {
      TL_CHECK(shape[i] >= 0, "tensor: bad view shape " << to_string(shape));
      known *= shape[i];
    }
  }
  if (infer >= 0) {
    TL_CHECK(known > 0 && numel() % known == 0,
             "tensor: cannot view " << to_string(shape_) << " as " << to_string(shape));
    shape[static_cast<std::size_t>(infer)] = numel() / known;
  }
  TL_CHECK(numel_of(shape) == numel(),
           "tensor: cannot view " << to_string(shape_) << " as " << to_string(shape));
  Tensor t = *this;
  t.meta_.reset();
  t.shape_ = std::move(shape);
  return t;
}

Tensor Tensor::rows(int64_t begin, int64_t end) const {
  TL_CHECK(defined() && rank() >= 1, "tensor: rows() needs a tensor of rank >= 1");
  TL_CHECK(0 <= begin && begin <= end && end <= shape_[0],
           "tensor: rows [" << begin << ", " << end << ") out of " << shape_[0]);
  Tensor t = *this;
  t.meta_.reset();
  const int64_t row = shape_[0] ? numel() / shape_[0] : 0;
  t.offset_ = offset_ + begin * row;
  t.shape_[0] = end - begin;
  return t;
}

Tensor& Tensor::requires_grad_(bool on) {
  TL_CHECK(defined(), "tensor: requires_grad_ on an undefined tensor");
  if (on) {
    TL_CHECK(dtype_ != DType::I32, "tensor: an i32 tensor cannot require gradients");
    TL_CHECK(dtype_ != DType::F16, "tensor: an f16 tensor cannot require gradients (fp16 storage is for inference)");
    if (!meta_) meta_ = std::make_shared<AutogradMeta>();
  } else {
    meta_.reset();
  }
  return *this;
}

Tensor Tensor::grad() const { return meta_ ? meta_->grad : Tensor(); }

void Tensor::zero_grad() {
  if (meta_) meta_->grad = Tensor();
}

Tensor Tensor::detach() const {
  Tensor t = *this;
  t.meta_.reset();
  return t;
}

}  // namespace trafficloc::tensor
