// TEMPORARY during development: forwards to the reference until the Highway kernel lands.
#include "kernels/simd/correlation_simd.hpp"

namespace sightline::correlation_kernel::simd {
std::size_t workspace_bytes(const Params&) noexcept { return 64; }
void surfaces(GrayView frame1, GrayView frame2, std::span<const Query> queries, const Params& params,
              float* out, void*) noexcept {
  surfaces_reference(frame1, frame2, queries, params, out);
}
}  // namespace sightline::correlation_kernel::simd
