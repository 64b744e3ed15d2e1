#include "vision/harris_opencl.hpp"

#include <algorithm>
#include <string>

#include "kernels/opencl/sources.hpp"
#include "opencl/runtime.hpp"

namespace sightline::opencl {

void harris_response(const cv::UMat& src, Rect roi, const harris_kernel::Params& params,
                     cv::UMat& dst) {
  const Activation active;
  const int radius = params.block_size / 2;
  // Products are needed on the border-extended window's columns and rows that lie in the image;
  // every extended index outside maps into that range (see kernels/simd/harris_simd.cpp).
  const int col_begin = std::max(0, roi.x - radius);
  const int col_end = std::min(src.cols, roi.x + roi.width + radius);
  const int row_begin = std::max(0, roi.y - radius);
  const int row_end = std::min(src.rows, roi.y + roi.height + radius);
  const int cols = col_end - col_begin, rows = row_end - row_begin;

  const std::string options = "-D BORDER=" + std::to_string(static_cast<int>(params.border)) +
                              " -D BLOCK_SIZE=" + std::to_string(params.block_size);
  cv::ocl::Kernel products_kernel = kernel("harris", sources::harris, "harris_products", options);
  cv::ocl::Kernel response_kernel = kernel("harris", sources::harris, "harris_response", options);

  cv::UMat products(rows, cols, CV_32SC4);
  dst.create(roi.height, roi.width, CV_32FC1);

  products_kernel.args(cv::ocl::KernelArg::ReadOnly(src),
                       cv::ocl::KernelArg::PtrWriteOnly(products), static_cast<int>(products.step),
                       col_begin, row_begin, cols, rows);
  run_2d(products_kernel, "harris_products", cols, rows);

  response_kernel.args(cv::ocl::KernelArg::PtrReadOnly(products), static_cast<int>(products.step),
                       col_begin, row_begin, src.rows, src.cols, cv::ocl::KernelArg::WriteOnly(dst),
                       roi.x, roi.y, params.k, harris_kernel::response_scale(params.block_size));
  run_2d(response_kernel, "harris_response", roi.width, roi.height);
}

}  // namespace sightline::opencl
