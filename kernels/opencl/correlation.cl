// TEMPORARY during development: replaced by the real kernel.
#pragma OPENCL FP_CONTRACT OFF
