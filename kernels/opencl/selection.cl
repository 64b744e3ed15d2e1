// Feature selection's candidate pass in OpenCL C: the contract of fallback/selection.hpp.
// Built by core/src/vision/selection_opencl.cpp with -D SEGMENT=<pixels per item>.
// One item per SEGMENT pixels of a response row: every pixel's finiteness, and in the area the peak
// and the 3 x 3 local-maximum test, literally selection_kernel::is_candidate. Candidates are compacted
// through an atomic counter, so their order is arbitrary: the host sorts them into row-major order.
// No arithmetic, comparisons only: nothing to round.

#pragma OPENCL FP_CONTRACT OFF

#ifndef SEGMENT
#error "SEGMENT must be defined (pixels per work item)"
#endif

// The floor is constant (the contract's relative = 0): floor_value = candidate_floor(min_strength),
// pass_value = pass_level(floor_value).
// state[0]: candidates found (may exceed capacity only if the bound were wrong: they are dropped and
// the host reports it); state[1]: bits of the peak, max(+0, area values >= pass_value), a float >= +0,
// so its bits order as ints; state[2]: non-zero when a value is not finite.
// out: capacity triples (x, y, bits of the value).
__kernel void selection_candidates(__global const uchar* response, int step, int offset, int rows,
                                   int cols, int area_x0, int area_y0, int area_x1, int area_y1,
                                   float floor_value, float pass_value, __global int* state, __global int* out,
                                   int capacity) {
  const int y = get_global_id(1);
  const int x_begin = get_global_id(0) * SEGMENT;
  if (y >= rows || x_begin >= cols) return;
  const int x_end = min(x_begin + SEGMENT, cols);
  __global const float* row = (__global const float*)(response + offset + y * step);
  __global const float* above = y > 0 ? (__global const float*)(response + offset + (y - 1) * step) : 0;
  __global const float* below = y + 1 < rows ? (__global const float*)(response + offset + (y + 1) * step) : 0;
  const bool area_row = y >= area_y0 && y < area_y1;
  int bad = 0;
  float peak = 0.0f;
  for (int x = x_begin; x < x_end; ++x) {
    const float v = row[x];
    bad |= !isfinite(v);
    if (!area_row || x < area_x0 || x >= area_x1) continue;
    if (v >= pass_value && v > peak) peak = v;
    if (!(v > 0.0f) || !(v >= floor_value)) continue;
    const bool left = x > 0, right = x + 1 < cols;
    if (above && ((left && above[x - 1] >= v) || above[x] >= v || (right && above[x + 1] >= v))) continue;
    if (left && row[x - 1] >= v) continue;
    if (right && row[x + 1] > v) continue;
    if (below && ((left && below[x - 1] > v) || below[x] > v || (right && below[x + 1] > v))) continue;
    const int i = atomic_inc(&state[0]);
    if (i < capacity) {
      out[3 * i] = x;
      out[3 * i + 1] = y;
      out[3 * i + 2] = as_int(v);
    }
  }
  if (bad) atomic_or(&state[2], 1);
  if (peak > 0.0f) atomic_max(&state[1], as_int(peak));
}
