// The SIMD Harris kernel (one Highway source compiled for every target, dispatched at run time).
// It implements fallback/harris.hpp to the bit; see that header for the arithmetic.
#pragma once

#include <cstddef>

#include "fallback/harris.hpp"

namespace sightline::harris_kernel::simd {

struct Job {
  GrayView src;
  Rect roi;  // output rectangle inside src
  Params params;
  double scale = 0;    // response_scale(params.block_size)
  FloatImageView out;  // roi.width x roi.height
  // The caller reads the response right away (feature selection): never bypass the caches, which a
  // large output otherwise does with streaming stores. The bits are the same either way.
  bool cached_output = false;
};

// Bytes of scratch one call of response_rows needs (each concurrent strip needs its own).
std::size_t workspace_bytes(const Job& job) noexcept;

// A caller's ear on a strip as it goes: after each output row, call(context, done) with output rows
// [row_begin, done) written (ROI coordinates), so that the caller may read rows while they are
// still in the caches (feature selection's candidate pass, fused with Harris). call must not throw.
struct RowsWritten {
  void (*call)(void* context, int done) noexcept = nullptr;
  void* context = nullptr;
};

// Writes output rows [row_begin, row_end) of the ROI (ROI coordinates). Any split of the rows into
// strips yields the same bits: the window sums are exact integers.
// `workspace` must hold workspace_bytes(job) bytes, aligned to 64.
void response_rows(const Job& job, int row_begin, int row_end, void* workspace,
                   RowsWritten written = {}) noexcept;

}  // namespace sightline::harris_kernel::simd
