// Correlation search (paper, eq. 3) in OpenCL C: the contract of fallback/correlation.hpp.
// Built by core/src/vision/correlation_opencl.cpp with -D TEMPLATE_SIZE=<odd 3..31>,
// -D SEARCH_RADIUS=<1..32>, -D VEC=<4|8|16> (the lanes of one item) and -D PIXEL=<uchar|int> (how
// local memory holds pixels: int saves the widening on CPUs, uchar saves local memory).
//
// One work-group per query. Its template and its search patch (the union of all its windows) are
// staged in local memory; then each item scores a strip of VEC offsets on consecutive rows. Strips
// run along dx over the SIDE / VEC full strips; the SIDE % VEC columns left over are scored by
// strips along dy on a transposed copy of their part of the patch, so that no lane is wasted on
// offsets past the surface's edge (transposing template and patch transposes the surface).
// sum(W^2) slides from row to row: the entering window row is added and the leaving one dropped.
// All sums are exact int32; score() is repeated literally.

#pragma OPENCL FP_CONTRACT OFF
#pragma OPENCL EXTENSION cl_khr_fp64 : enable

#ifndef TEMPLATE_SIZE
#error "TEMPLATE_SIZE must be defined (odd, 3..31)"
#endif
#ifndef SEARCH_RADIUS
#error "SEARCH_RADIUS must be defined (1..32)"
#endif
#ifndef VEC
#error "VEC must be defined (4, 8 or 16)"
#endif
#ifndef PIXEL
#error "PIXEL must be defined (uchar or int)"
#endif

#define W TEMPLATE_SIZE
#define HALF (W / 2)
#define SIDE (2 * SEARCH_RADIUS + 1)
#define PATCH (SIDE + W - 1)               // the search patch is PATCH x PATCH pixels
#define FULL_STRIPS (SIDE / VEC)           // strips along dx, each VEC columns of the surface
#define REMAINDER (SIDE % VEC)             // columns left to the transposed strips (SIDE is odd)
#define T_STRIPS ((SIDE + VEC - 1) / VEC)  // strips along dy over those columns
#define T_ROWS (REMAINDER + W - 1)         // transposed patch: T_ROWS rows (patch columns) of
#define T_PITCH (T_STRIPS * VEC + W - 1)   // T_PITCH pixels; past PATCH they are 0 (unused lanes)

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define intV CAT(int, VEC)
#define floatV CAT(float, VEC)
#define doubleV CAT(double, VEC)
#define vloadV CAT(vload, VEC)
#define vstoreV CAT(vstore, VEC)
#define convert_intV CAT(convert_int, VEC)
#define convert_floatV CAT(convert_float, VEC)
#define convert_doubleV CAT(convert_double, VEC)

// The pixels of lanes 0..VEC-1 at column u of the row at p.
#define PIXELS(p, u) convert_intV(vloadV(0, (p) + (u)))

// Scores one strip: lane i, row b is the window whose top-left pixel is img[b * pitch + i] against
// the template element (v, u) at tmpl[v * t_row + u * t_col], for rows b_begin..b_end-1 (b_begin <
// b_end). The score goes to out[i * out_lane + b * out_row] for lanes i < lanes.
inline void score_strip(__local const PIXEL* img, int pitch, __local const PIXEL* tmpl, int t_row,
                        int t_col, int tt, int b_begin, int b_end, __global float* out,
                        int out_lane, int out_row, int lanes) {
  intV ww = (intV)(0);
  for (int v = 0; v < W; ++v) {
    __local const PIXEL* p = img + (b_begin + v) * pitch;
#pragma unroll
    for (int u = 0; u < W; ++u) {
      const intV a = PIXELS(p, u);
      ww += a * a;
    }
  }
  for (int b = b_begin; b < b_end; ++b) {
    if (b > b_begin) {
      __local const PIXEL* enter = img + (b + W - 1) * pitch;
      __local const PIXEL* leave = img + (b - 1) * pitch;
#pragma unroll
      for (int u = 0; u < W; ++u) {
        const intV a = PIXELS(enter, u), c = PIXELS(leave, u);
        ww += a * a - c * c;
      }
    }
    intV tw = (intV)(0);
    for (int v = 0; v < W; ++v) {
      __local const PIXEL* p = img + (b + v) * pitch;
      __local const PIXEL* t = tmpl + v * t_row;
#pragma unroll
      for (int u = 0; u < W; ++u) tw += (int)t[u * t_col] * PIXELS(p, u);
    }
    // correlation_kernel::score(), in its normative order.
    const intV den = tt + ww;
    const floatV ratio = convert_floatV(convert_doubleV(2 * tw) / convert_doubleV(den));
    const floatV score = select(ratio, (floatV)(0.0f), den == 0);
    __global float* o = out + b * out_row;
    if (out_lane == 1 && lanes == VEC) {
      vstoreV(score, 0, o);
    } else {
      float lane[VEC];
      vstoreV(score, 0, lane);
      for (int i = 0; i < lanes; ++i) o[i * out_lane] = lane[i];
    }
  }
}

// queries: (template_x, template_y, search_x, search_y) per query. Work-groups of
// (FULL_STRIPS + T_STRIPS) x n items, one per query along dimension 1; item (x, y) scores rows
// y * rows_per_item onwards of its strip. surfaces: a row of SIDE * SIDE floats per query.
__kernel void correlation_surfaces(__global const uchar* frame1, int step1, int offset1,
                                   __global const uchar* frame2, int step2, int offset2,
                                   __global const int4* queries,
                                   __global uchar* surfaces, int surfaces_step, int surfaces_offset,
                                   int rows_per_item) {
  __local PIXEL tmpl[W * W];
  __local PIXEL patch[PATCH * PATCH];
  __local PIXEL patch_t[T_ROWS * T_PITCH];

  const int q = get_group_id(1);
  const int4 query = queries[q];
  const int lx = get_local_id(0), ly = get_local_id(1);
  const int item = ly * get_local_size(0) + lx, items = get_local_size(0) * get_local_size(1);

  // Staging, a row per item (contiguous rows copy fast on CPUs and are few).
  __global const uchar* t_src = frame1 + offset1 + (query.y - HALF) * step1 + (query.x - HALF);
  for (int y = item; y < W; y += items)
    for (int x = 0; x < W; ++x) tmpl[y * W + x] = t_src[y * step1 + x];
  __global const uchar* p_src = frame2 + offset2 + (query.w - SEARCH_RADIUS - HALF) * step2 +
                                (query.z - SEARCH_RADIUS - HALF);
  for (int y = item; y < PATCH; y += items)
    for (int x = 0; x < PATCH; ++x) patch[y * PATCH + x] = p_src[y * step2 + x];
  __global const uchar* c_src = p_src + (SIDE - REMAINDER);
  for (int c = item; c < T_ROWS; c += items) {
    for (int y = 0; y < T_PITCH; ++y) {
      patch_t[c * T_PITCH + y] = y < PATCH ? c_src[y * step2 + c] : 0;
    }
  }
  barrier(CLK_LOCAL_MEM_FENCE);

  int tt = 0;
  for (int i = 0; i < W * W; ++i) tt += (int)tmpl[i] * (int)tmpl[i];
  __global float* surface =
      (__global float*)(surfaces + surfaces_offset + (size_t)q * surfaces_step);
  const int b_begin = ly * rows_per_item;
  if (lx < FULL_STRIPS) {
    // Lanes along dx: columns lx * VEC.., rows dy.
    if (b_begin < SIDE) {
      score_strip(patch + lx * VEC, PATCH, tmpl, W, 1, tt, b_begin,
                  min(SIDE, b_begin + rows_per_item), surface + lx * VEC, 1, SIDE, VEC);
    }
  } else if (lx < FULL_STRIPS + T_STRIPS) {
    // Lanes along dy: rows dy0.., columns SIDE - REMAINDER + b; the template is read transposed.
    const int dy0 = (lx - FULL_STRIPS) * VEC;
    if (b_begin < REMAINDER) {
      score_strip(patch_t + dy0, T_PITCH, tmpl, 1, W, tt, b_begin,
                  min(REMAINDER, b_begin + rows_per_item),
                  surface + dy0 * SIDE + (SIDE - REMAINDER), SIDE, 1, min(VEC, SIDE - dy0));
    }
  }
}
