// Must not compile: tests/tensor/CMakeLists.txt builds this with PROBE_CASE set and passes when
// the compiler stops on the push-constant check of src/tensor/vulkan/dispatch.hpp.
#include <cstdint>

#include "tensor/vulkan/dispatch.hpp"

namespace trafficloc::tensor::vulkan {

#if PROBE_CASE == 1
// One member more than shaders/nn/unary.comp's block { uint n, x_off, y_off; float alpha; }.
struct ProbePush { uint32_t n, x_off, y_off; float alpha; uint32_t extra; };
#elif PROBE_CASE == 2
// One member less: the shader would read alpha from undefined bytes.
struct ProbePush { uint32_t n, x_off, y_off; };
#else
// Over the 128 bytes that every device has.
struct ProbePush { uint32_t words[33]; };
#endif

void probe() { check_push<shaders::nn_unary, ProbePush>(); }

}  // namespace trafficloc::tensor::vulkan
