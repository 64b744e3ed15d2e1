// Harris response (reference paper, eqs. 1-2) in OpenCL C: the contract of fallback/harris.hpp.
// Built by core/src/vision/harris_opencl.cpp with -D BORDER=<0 reflect101 | 1 replicate | 2 reflect>
// and -D BLOCK_SIZE=<3..15>. Two passes: the exact integer products of the Sobel derivatives over the
// product columns/rows, then the window sums of the border-extended products and the float64 finish.

#pragma OPENCL FP_CONTRACT OFF
#pragma OPENCL EXTENSION cl_khr_fp64 : enable

#ifndef BORDER
#error "BORDER must be defined (0 reflect101, 1 replicate, 2 reflect)"
#endif
#ifndef BLOCK_SIZE
#error "BLOCK_SIZE must be defined"
#endif
#define RADIUS (BLOCK_SIZE / 2)

// cv::borderInterpolate, literally as sightline::border_index does it.
inline int border_index(int p, int len) {
  if ((uint)p < (uint)len) return p;
#if BORDER == 1
  return p < 0 ? 0 : len - 1;
#else
  if (len == 1) return 0;
  const int delta = BORDER == 0 ? 1 : 0;
  do {
    if (p < 0)
      p = -p - 1 + delta;
    else
      p = len - 1 - (p - len) - delta;
  } while ((uint)p >= (uint)len);
  return p;
#endif
}

// One item per product pixel: image column col_begin + x, image row row_begin + y.
// products: int4 (xx, xy, yy, 0) per pixel, rows of products_step bytes.
__kernel void harris_products(__global const uchar* src, int src_step, int src_offset,
                              int src_rows, int src_cols,
                              __global int4* products, int products_step,
                              int col_begin, int row_begin, int cols, int rows) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= cols || y >= rows) return;
  const int cx = col_begin + x, cy = row_begin + y;
  const int xl = border_index(cx - 1, src_cols), xr = border_index(cx + 1, src_cols);
  __global const uchar* above = src + src_offset + border_index(cy - 1, src_rows) * src_step;
  __global const uchar* centre = src + src_offset + cy * src_step;
  __global const uchar* below = src + src_offset + border_index(cy + 1, src_rows) * src_step;
  const int ix = ((int)above[xr] - (int)above[xl]) + 2 * ((int)centre[xr] - (int)centre[xl]) +
                 ((int)below[xr] - (int)below[xl]);
  const int iy = ((int)below[xl] - (int)above[xl]) + 2 * ((int)below[cx] - (int)above[cx]) +
                 ((int)below[xr] - (int)above[xr]);
  __global int4* out = (__global int4*)((__global uchar*)products + y * products_step);
  out[x] = (int4)(ix * ix, ix * iy, iy * iy, 0);
}

// One item per output pixel (roi_x + x, roi_y + y) of the image.
__kernel void harris_response(__global const int4* products, int products_step,
                              int col_begin, int row_begin, int src_rows, int src_cols,
                              __global uchar* dst, int dst_step, int dst_offset,
                              int dst_rows, int dst_cols,
                              int roi_x, int roi_y, double k, double scale) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= dst_cols || y >= dst_rows) return;
  int4 sum = (int4)(0);
  for (int dy = -RADIUS; dy <= RADIUS; ++dy) {
    const int py = border_index(roi_y + y + dy, src_rows) - row_begin;
    __global const int4* row = (__global const int4*)((__global const uchar*)products +
                                                      py * products_step);
    for (int dx = -RADIUS; dx <= RADIUS; ++dx) {
      sum += row[border_index(roi_x + x + dx, src_cols) - col_begin];
    }
  }
  // harris::finish(), in its normative order.
  const double a = (double)sum.x, b = (double)sum.y, c = (double)sum.z;
  const double det = a * c - b * b;
  const double trace = a + c;
  const double r = (det - k * (trace * trace)) * scale;
  __global float* out = (__global float*)(dst + dst_offset + y * dst_step);
  out[x] = (float)r;
}
