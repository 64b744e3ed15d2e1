// Per-target (included inside each kernel's HWY_NAMESPACE pass, so no include guard): whether this
// target's vectors are sizeless types (SVE, RVV). Those may be neither array elements nor struct
// members, so the kernels keep such vectors in named locals there.
#undef SIGHTLINE_SIZELESS_VECTORS
#if HWY_TARGET == HWY_SVE || HWY_TARGET == HWY_SVE2 || HWY_TARGET == HWY_SVE_256 || \
    HWY_TARGET == HWY_SVE2_128 || HWY_TARGET == HWY_RVV
#define SIGHTLINE_SIZELESS_VECTORS 1
#else
#define SIGHTLINE_SIZELESS_VECTORS 0
#endif
