// SIMD correlation search (eq. 3): one Highway body compiled for every target (foreach_target.h).
//
// Per query, R is the span x span search region of frame 2 (span = 2s + w) that the windows cover.
//
// Flattened offsets. Offset (dx, dy) is k = (dy + s) side + (dx + s), the output order. A window
// sum sum_v sum_u f(R[dy + v][dx + u]) is sum_v sum_g plane_g[k + v side], where plane_g holds, at
// r side + x, the K pixels R[r][x + K g .. x + K g + K - 1] packed into one 32-bit lane. Over k the
// loads run on across offset rows, so every lane is an offset (s = 16: 1089 offsets are 69 vectors
// of 16, where 33 rows of 33 would take 99).
//
// sum TW. Each lane accumulates packed dot products of plane_g with the broadcast template piece
// T[v][K g ..], in register blocks of up to kBlock vectors. AVX3_DL: vpdpbusd on 4 bytes, T
// unsigned and R - 128 signed, so a lane holds sum T (R - 128) = sum TR - 128 sum T. The other
// targets: pmaddwd (or its emulation) on int16 pairs.
//
// sum W^2. The planes' self-products give each region row's horizontal boxes, flattened the same
// way (AVX3_DL: sum R (R - 128) + 128 sum R, two vpdpbusd); the vertical boxes are running sums
// down the offset rows.
//
// Score. correlation_kernel::score(), in float32 where that provably gives the same bits (Score()).
// All sums are exact int32 (below 2^27, see fallback/correlation.hpp), so every target gives the
// reference's bits.
#include "kernels/simd/correlation_simd.hpp"

#include <algorithm>
#include <cstring>

#include "kernels/simd/widest_vector.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/simd/correlation_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#ifndef SIGHTLINE_CORRELATION_SIMD_LAYOUT
#define SIGHTLINE_CORRELATION_SIMD_LAYOUT
namespace sightline::correlation_kernel::simd {
namespace {

// Spare int32 elements after every array, so that whole vectors may run past its end: four of the
// widest vectors (64 on x86).
constexpr std::size_t kSlack = 4 * sightline::simd::kWidestVectorBytes / sizeof(std::int32_t);
// A zero-padded copy of one region row, for rows whose vector loads would run past the image.
constexpr std::size_t kRowBytes = 4 * sightline::simd::kWidestVectorBytes;
// The fewest pixels any target packs into a lane: it decides how many planes the workspace holds.
constexpr int kMinPack = 2;

constexpr std::size_t round_up(std::size_t n, std::size_t a) { return (n + a - 1) / a * a; }

// The workspace, in int32 elements; every array starts on a 64-byte boundary.
struct Layout {
  int w, half, s, side, span;
  int max_groups;       // ceil(w / kMinPack): planes per template row
  std::size_t flat;     // span * side: one region plane, rows of side lanes
  std::size_t plane;    // its length with slack
  std::size_t surface;  // side * side with slack
  std::size_t pieces;   // packed template pieces, w * max_groups with slack
  std::size_t row;      // one packed region row with slack

  explicit Layout(const Params& p)
      : w(p.template_size),
        half(p.template_size / 2),
        s(p.search_radius),
        side(p.side()),
        span(2 * p.search_radius + p.template_size),
        max_groups((p.template_size + kMinPack - 1) / kMinPack),
        flat(static_cast<std::size_t>(span) * static_cast<std::size_t>(side)),
        plane(round_up(flat + kSlack, 16)),
        surface(round_up(p.surface_size() + kSlack, 16)),
        pieces(round_up(static_cast<std::size_t>(w * max_groups) + kSlack, 16)),
        row(round_up(static_cast<std::size_t>(span) + 2 * kSlack, 16)) {}

  std::size_t planes_at() const { return 0; }
  std::size_t sums_at() const { return planes_at() + static_cast<std::size_t>(max_groups) * plane; }
  std::size_t ww_at() const { return sums_at() + plane; }
  std::size_t pieces_at() const { return ww_at() + surface; }
  std::size_t row_at() const { return pieces_at() + pieces; }
  std::size_t bytes_at() const { return row_at() + row; }  // kRowBytes bytes follow
  std::size_t total_bytes() const { return bytes_at() * sizeof(std::int32_t) + kRowBytes; }
};

}  // namespace
}  // namespace sightline::correlation_kernel::simd
#endif

HWY_BEFORE_NAMESPACE();
namespace sightline::correlation_kernel::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DI = hn::ScalableTag<std::int32_t>;
using VI = hn::Vec<DI>;

// One call's geometry and scratch.
struct Work {
  int w, half, side, span;
  int groups;                     // planes per template row: ceil(w / kPack)
  std::size_t flat, plane;        // a region plane's used length and its stride
  std::size_t offsets;            // side * side
  std::int32_t* planes;           // groups planes
  std::int32_t* sums;             // sum W^2 of each region row's windows, then sum TW
  std::int32_t* ww;               // sum W^2 per offset
  std::int32_t* pieces;           // the packed template: w rows of groups lanes
  std::int32_t* packed;           // one packed region row (targets that copy it into the planes)
  std::uint8_t* spare;            // a zero-padded region row
  const std::uint8_t* image_end;  // one past frame 2's last byte
};

struct TemplateSums {
  std::int32_t t, tt;  // sum T, sum T^2
};

// The template, packed like the planes, by plain code (any packing); returns its sums.
template <int kPack>
HWY_INLINE TemplateSums PackTemplateScalar(const Work& work, GrayView frame1, const Query& query) {
  TemplateSums sums{0, 0};
  for (int v = 0; v < work.w; ++v) {
    const std::uint8_t* t =
        frame1.row(query.template_y - work.half + v) + query.template_x - work.half;
    for (int u = 0; u < work.w; ++u) {
      sums.t += t[u];
      sums.tt += t[u] * t[u];
    }
    for (int g = 0; g < work.groups; ++g) {
      std::uint32_t piece = 0;
      for (int j = 0; j < kPack && kPack * g + j < work.w; ++j)
        piece |= std::uint32_t{t[kPack * g + j]} << (j * (32 / kPack));
      work.pieces[v * work.groups + g] = static_cast<std::int32_t>(piece);
    }
  }
  return sums;
}

// ---- The packing: how a lane holds K pixels, and what each target does with them. ----
// Each variant provides kPack, PackedDot(acc, template lanes, image lanes), correction(sum T) (what
// turns the lanes' sums into sum TW) and a Packer with PackTemplate(), PackRegion() and
// RowSquares().
#if HWY_TARGET == HWY_AVX3_DL
// Bytes: template unsigned, region - 128 signed (vpdpbusd's operand types).
constexpr int kPack = 4;

// acc + the sum over each lane's 4 bytes of u (unsigned) * s (signed): vpdpbusd. Highway 1.0.3's
// AVX3_DL target does not enable AVX-512 VNNI (every CPU it selects has it: Ice Lake, Zen 4), and
// clang lets no pragma add it to Highway's target attribute, so the instruction is written out: the
// assembler needs no flag, s may stay in memory, and it runs as fast as GCC's intrinsic under a
// target pragma.
HWY_INLINE __m512i DotBytes(__m512i acc, __m512i u, __m512i s) {
  asm("vpdpbusd %2, %1, %0" : "+v"(acc) : "v"(u), "vm"(s));
  return acc;
}

// acc + the sum over each lane's 4 bytes of tmpl (unsigned) * image (signed).
HWY_INLINE VI PackedDot(VI acc, VI tmpl, VI image) {
  return VI{DotBytes(acc.raw, tmpl.raw, image.raw)};
}

// sum T (R - 128) + 128 sum T = sum TR.
constexpr std::int32_t correction(std::int32_t sum_t) { return 128 * sum_t; }

class Packer {
 public:
  explicit Packer(const Work& work) : work_(work) {
    // Lane i takes bytes i .. i + 3.
    alignas(64) static constexpr std::uint8_t kWindows[64] = {
        0,  1,  2,  3,  1,  2,  3,  4,  2,  3,  4,  5,  3,  4,  5,  6,  4,  5,  6,  7,  5,  6,
        7,  8,  6,  7,  8,  9,  7,  8,  9,  10, 8,  9,  10, 11, 9,  10, 11, 12, 10, 11, 12, 13,
        11, 12, 13, 14, 12, 13, 14, 15, 13, 14, 15, 16, 14, 15, 16, 17, 15, 16, 17, 18};
    const __m512i windows = _mm512_load_si512(kWindows);
    for (int g = 0; g < work.groups; ++g)  // 4g + 18 < 64 for every group (w <= 31)
      index_[g] = _mm512_add_epi8(windows, _mm512_set1_epi8(static_cast<char>(4 * g)));
    const int used = work.w - 4 * (work.groups - 1);  // the last group's bytes inside the template
    last_ = 0;
    for (int lane = 0; lane < 16; ++lane) last_ |= ((__mmask64{1} << used) - 1) << (4 * lane);
    bias_ = _mm512_set1_epi8(static_cast<char>(0x80));
    ones_ = _mm512_set1_epi8(1);
  }

  // Each template row's first w bytes, zero-padded, are its pieces (little-endian lanes).
  HWY_INLINE TemplateSums PackTemplate(GrayView frame1, const Query& query) const {
    const __mmask64 row_bytes = (__mmask64{1} << work_.w) - 1;
    __m512i products = _mm512_setzero_si512(), pixels = _mm512_setzero_si512();
    for (int v = 0; v < work_.w; ++v) {
      const std::uint8_t* t =
          frame1.row(query.template_y - work_.half + v) + query.template_x - work_.half;
      const __m512i row = _mm512_maskz_loadu_epi8(row_bytes, t);
      // Overlaps the next row's pieces, written after.
      _mm512_storeu_si512(work_.pieces + v * work_.groups, row);
      products = DotBytes(products, row, _mm512_xor_si512(row, bias_));  // sum T (T - 128)
      pixels = DotBytes(pixels, row, ones_);
    }
    const std::int32_t sum_t = _mm512_reduce_add_epi32(pixels);
    return {sum_t, _mm512_reduce_add_epi32(products) + 128 * sum_t};
  }

  // Region rows from src (stride bytes apart): plane_g[r side + x] = R[r][x + 4g .. x + 4g + 3] -
  // 128 bytewise, the last group's bytes past the template as 0 - 128. Masked loads never touch a
  // byte past the region; vpermb makes 16 lanes of one group from one load.
  HWY_INLINE void PackRegion(const std::uint8_t* src, std::ptrdiff_t stride) const {
    const int side = work_.side, span = work_.span, last = work_.groups - 1;
    const std::size_t plane = work_.plane;
    std::int32_t* dst = work_.planes;
    for (int r = 0; r < span; ++r, src += stride, dst += side) {
      for (int x = 0; x < side; x += 16) {  // the last chunk runs into row r + 1, written after
        const int rest = span - x;          // > 0, since x < side <= span
        const __mmask64 valid = rest >= 64 ? ~__mmask64{0} : (__mmask64{1} << rest) - 1;
        const __m512i bytes = _mm512_xor_si512(_mm512_maskz_loadu_epi8(valid, src + x), bias_);
        std::int32_t* out = dst + x;
        for (int g = 0; g < last; ++g, out += plane)
          _mm512_storeu_si512(out, _mm512_permutexvar_epi8(index_[g], bytes));
        _mm512_storeu_si512(out, _mm512_mask_permutexvar_epi8(bias_, last_, index_[last], bytes));
      }
    }
  }

  // sum R^2 over the planes' lanes at flattened index i: sum R (R - 128) + 128 sum R.
  HWY_INLINE VI RowSquares(std::size_t i) const {
    __m512i products = _mm512_setzero_si512(), pixels = _mm512_setzero_si512();
    for (int g = 0; g < work_.groups; ++g) {
      const __m512i image = _mm512_load_si512(work_.planes + g * work_.plane + i);
      const __m512i pixel = _mm512_xor_si512(image, bias_);
      products = DotBytes(products, pixel, image);
      pixels = DotBytes(pixels, pixel, ones_);
    }
    return VI{_mm512_add_epi32(products, _mm512_slli_epi32(pixels, 7))};
  }

 private:
  const Work& work_;
  __m512i index_[8];
  __mmask64 last_;
  __m512i bias_, ones_;
};

#else
constexpr int kPack = 2;  // int16 pairs (pixels are 0..255, so both halves are non-negative)

// acc + lo * lo + hi * hi of each lane's int16 pairs.
HWY_INLINE VI PackedDot(VI acc, VI a, VI b) {
#if HWY_ARCH_X86 && HWY_TARGET != HWY_SCALAR && HWY_TARGET != HWY_EMU128
  // pmaddwd: on x86 ReorderWidenMulAccumulate keeps the whole sum in sum0 and leaves sum1 alone.
  const hn::Repartition<std::int16_t, DI> d16;
  VI unused = hn::Zero(DI());
  return hn::ReorderWidenMulAccumulate(DI(), hn::BitCast(d16, a), hn::BitCast(d16, b), acc, unused);
#else
  const VI low = hn::Set(DI(), 0xFFFF);
  const VI lo = hn::Mul(hn::And(a, low), hn::And(b, low));
  const VI hi = hn::Mul(hn::ShiftRight<16>(a), hn::ShiftRight<16>(b));
  return hn::Add(acc, hn::Add(lo, hi));
#endif
}

constexpr std::int32_t correction(std::int32_t) { return 0; }

class Packer {
 public:
  explicit Packer(const Work& work) : work_(work) {
    last_ = work.w % 2 ? 0xFFFF : -1;  // an odd template's last pair holds one pixel
  }

  HWY_INLINE TemplateSums PackTemplate(GrayView frame1, const Query& query) const {
    return PackTemplateScalar<kPack>(work_, frame1, query);
  }

  // Region rows from src (stride bytes apart): plane_g[r side + x] holds R[r][x + 2g] in its low
  // and R[r][x + 2g + 1] in its high half, the last group's pixel past the template as 0.
  HWY_INLINE void PackRegion(const std::uint8_t* src, std::ptrdiff_t stride) const {
    for (int r = 0; r < work_.span; ++r, src += stride) PackRow(src, r);
  }

  // sum R^2 over the planes' lanes at flattened index i.
  HWY_INLINE VI RowSquares(std::size_t i) const {
    const DI d;
    VI sum = hn::Zero(d);
    for (int g = 0; g < work_.groups; ++g) {
      const VI image = hn::Load(d, work_.planes + g * work_.plane + i);
      sum = PackedDot(sum, image, image);
    }
    return sum;
  }

 private:
  // The packed row is built once and copied at each group's shift (whole vectors: the last one runs
  // into row r + 1, written after). A row whose loads would run past the image is read from a
  // zero-padded copy.
  HWY_INLINE void PackRow(const std::uint8_t* src, int r) const {
    const DI d;
    const hn::Rebind<std::uint8_t, DI> d8;
    const int lanes = static_cast<int>(hn::Lanes(d));
    const int chunked_side =
        static_cast<int>(round_up(static_cast<std::size_t>(work_.side), lanes));
    const int count = kPack * (work_.groups - 1) + chunked_side;  // packed lanes the copies read
    // The bytes those lanes' loads read.
    const std::size_t reach = round_up(static_cast<std::size_t>(count), lanes) + kPack - 1;
    if (static_cast<std::size_t>(work_.image_end - src) < reach) {
      std::memcpy(work_.spare, src, static_cast<std::size_t>(work_.span));  // the rest stays zero
      src = work_.spare;
    }
    for (int x = 0; x < count; x += lanes) {
      const VI first = hn::PromoteTo(d, hn::LoadU(d8, src + x));
      const VI second = hn::PromoteTo(d, hn::LoadU(d8, src + x + 1));
      hn::StoreU(hn::Or(first, hn::ShiftLeft<16>(second)), d, work_.packed + x);
    }
    std::int32_t* dst = work_.planes + static_cast<std::size_t>(r) * work_.side;
    const int last = work_.groups - 1;
    for (int g = 0; g < last; ++g)
      for (int x = 0; x < work_.side; x += lanes)
        hn::StoreU(hn::LoadU(d, work_.packed + kPack * g + x), d, dst + g * work_.plane + x);
    const VI keep = hn::Set(d, last_);
    for (int x = 0; x < work_.side; x += lanes) {
      const VI pair = hn::And(hn::LoadU(d, work_.packed + kPack * last + x), keep);
      hn::StoreU(pair, d, dst + last * work_.plane + x);
    }
  }

  const Work& work_;
  std::int32_t last_;
};
#endif

// ---- The body every target shares. ----

// sum W^2 per offset: each region row's horizontal boxes (flattened like the planes), then vertical
// boxes as running sums down the offset rows (exact integers, so nothing drifts).
HWY_INLINE void WindowSquares(const Work& work, const Packer& packer) {
  const DI d;
  const std::size_t lanes = hn::Lanes(d);
  const std::size_t rows_end = round_up(work.flat, lanes) + lanes;  // what the vertical pass reads
  for (std::size_t i = 0; i < rows_end; i += lanes)
    hn::Store(packer.RowSquares(i), d, work.sums + i);
  const int w = work.w, side = work.side;
  for (int x = 0; x < side; x += static_cast<int>(lanes)) {
    const std::int32_t* column = work.sums + x;
    VI box = hn::LoadU(d, column);
    for (int v = 1; v < w; ++v) box = hn::Add(box, hn::LoadU(d, column + v * side));
    hn::StoreU(box, d, work.ww + x);
    for (int dy = 1; dy < side; ++dy) {
      // Lanes past the row's end hold the next row's first offsets, with the same values.
      const VI enter = hn::LoadU(d, column + (dy + w - 1) * side);
      const VI leave = hn::LoadU(d, column + (dy - 1) * side);
      box = hn::Sub(hn::Add(box, enter), leave);
      hn::StoreU(box, d, work.ww + dy * side + x);
    }
  }
}

// Accumulators per block of the main loop: independent chains that hide the dot product's latency.
constexpr int kBlock = HWY_TARGET <= HWY_AVX3 ? 8 : 4;

// sum TW (before correction) of kB vectors of offsets from k: every template piece is broadcast
// once and meets the kB vectors of its plane.
#include "kernels/simd/sizeless-inl.hpp"
#if SIGHTLINE_SIZELESS_VECTORS
// Sizeless vectors form no arrays: the same block with named accumulators (kBlock is 4 here).
template <int kB>
HWY_INLINE void CorrelateBlock(const Work& work, std::size_t k) {
  static_assert(kB >= 1 && kB <= 4);
  const DI d;
  const std::size_t lanes = hn::Lanes(d);
  VI a0 = hn::Zero(d), a1 = hn::Zero(d), a2 = hn::Zero(d), a3 = hn::Zero(d);
  for (int v = 0; v < work.w; ++v) {
    const std::int32_t* row = work.planes + k + static_cast<std::size_t>(v) * work.side;
    const std::int32_t* piece = work.pieces + v * work.groups;
    for (int g = 0; g < work.groups; ++g) {
      const VI t = hn::Set(d, piece[g]);
      const std::int32_t* p = row + g * work.plane;
      a0 = PackedDot(a0, t, hn::LoadU(d, p));
      if constexpr (kB > 1) a1 = PackedDot(a1, t, hn::LoadU(d, p + lanes));
      if constexpr (kB > 2) a2 = PackedDot(a2, t, hn::LoadU(d, p + 2 * lanes));
      if constexpr (kB > 3) a3 = PackedDot(a3, t, hn::LoadU(d, p + 3 * lanes));
    }
  }
  hn::StoreU(a0, d, work.sums + k);
  if constexpr (kB > 1) hn::StoreU(a1, d, work.sums + k + lanes);
  if constexpr (kB > 2) hn::StoreU(a2, d, work.sums + k + 2 * lanes);
  if constexpr (kB > 3) hn::StoreU(a3, d, work.sums + k + 3 * lanes);
}
#else
template <int kB>
HWY_INLINE void CorrelateBlock(const Work& work, std::size_t k) {
  const DI d;
  const std::size_t lanes = hn::Lanes(d);
  VI acc[kB];
  for (int b = 0; b < kB; ++b) acc[b] = hn::Zero(d);
  for (int v = 0; v < work.w; ++v) {
    const std::int32_t* row = work.planes + k + static_cast<std::size_t>(v) * work.side;
    const std::int32_t* piece = work.pieces + v * work.groups;
    for (int g = 0; g < work.groups; ++g) {
      const VI t = hn::Set(d, piece[g]);
      const std::int32_t* p = row + g * work.plane;
      for (int b = 0; b < kB; ++b) acc[b] = PackedDot(acc[b], t, hn::LoadU(d, p + b * lanes));
    }
  }
  for (int b = 0; b < kB; ++b) hn::StoreU(acc[b], d, work.sums + k + b * lanes);
}
#endif

template <int kB = kBlock>
HWY_INLINE void CorrelateVectors(const Work& work, int count, std::size_t k) {
  if constexpr (kB > 1) {
    if (count < kB) return CorrelateVectors<kB - 1>(work, count, k);
  }
  CorrelateBlock<kB>(work, k);
}

// sum TW over whole vectors of offsets (the lanes past the last offset are never scored), in blocks
// of near-equal size: no short block whose single chain would wait on the dot product's latency.
HWY_INLINE void Correlate(const Work& work) {
  const std::size_t lanes = hn::Lanes(DI());
  const int vectors = static_cast<int>((work.offsets + lanes - 1) / lanes);
  const int blocks = (vectors + kBlock - 1) / kBlock;
  std::size_t k = 0;
  for (int b = 0; b < blocks; ++b) {
    const int count = vectors / blocks + (b < vectors % blocks ? 1 : 0);
    CorrelateVectors(work, count, k);
    k += static_cast<std::size_t>(count) * lanes;
  }
}

// correlation_kernel::score() on the lanes of dd from offset i: the float64 division, in its order.
template <class DD>
HWY_INLINE void ScoreDouble(DD dd, const Work& work, std::int32_t fix, std::int32_t sum_tt,
                            std::size_t i, float* out) {
  const hn::Rebind<std::int32_t, DD> di;
  const hn::Rebind<float, DD> df;
  const auto sum_tw = hn::Add(hn::LoadU(di, work.sums + i), hn::Set(di, fix));
  const auto num = hn::PromoteTo(dd, hn::ShiftLeft<1>(sum_tw));
  const auto den = hn::PromoteTo(dd, hn::Add(hn::Set(di, sum_tt), hn::LoadU(di, work.ww + i)));
  const auto q = hn::IfThenZeroElse(hn::Eq(den, hn::Zero(dd)), hn::Div(num, den));
  hn::StoreU(hn::DemoteTo(df, q), df, out + i);
}

// score() on the lanes of d from offset i. Where every den < 2^24, one float32 division gives the
// same bits: a = 2 sum_tw <= den = b (as sum (T - W)^2 >= 0), so both convert to float exactly and
// the division rounds a / b once. score() rounds a / b to float64 first, which cannot carry it
// across a float32 rounding midpoint: a / b that is not one lies more than 2^-49 (relative) from
// every midpoint (b < 2^24), far beyond float64's 2^-53, and a midpoint itself is exact in float64.
// At w <= 11, den <= 2 * 121 * 255^2 < 2^24 always; elsewhere the float64 path takes the vectors
// that need it.
template <class D>
HWY_INLINE void Score(D d, const Work& work, std::int32_t fix, std::int32_t sum_tt, std::size_t i,
                      float* out) {
  const hn::Rebind<float, D> df;
  const auto num = hn::ShiftLeft<1>(hn::Add(hn::LoadU(d, work.sums + i), hn::Set(d, fix)));
  const auto den = hn::Add(hn::Set(d, sum_tt), hn::LoadU(d, work.ww + i));
  if (HWY_LIKELY(hn::AllTrue(d, hn::Lt(den, hn::Set(d, 1 << 24))))) {
    const auto q = hn::Div(hn::ConvertTo(df, num), hn::ConvertTo(df, den));
    hn::StoreU(hn::IfThenZeroElse(hn::RebindMask(df, hn::Eq(den, hn::Zero(d))), q), df, out + i);
    return;
  }
  const hn::ScalableTag<double> dd;
  std::size_t j = i;
  const std::size_t end = i + hn::Lanes(d);
  if constexpr (hn::MaxLanes(D()) >= hn::MaxLanes(dd)) {
    for (; j + hn::Lanes(dd) <= end; j += hn::Lanes(dd)) ScoreDouble(dd, work, fix, sum_tt, j, out);
  }
  const hn::CappedTag<double, 1> d1;
  for (; j < end; ++j) ScoreDouble(d1, work, fix, sum_tt, j, out);
}

// Whole vectors, then the tail one lane at a time with the same body.
HWY_INLINE void Scores(const Work& work, TemplateSums t, float* out) {
  const std::int32_t fix = correction(t.t);
  const DI d;
  std::size_t i = 0;
  for (; i + hn::Lanes(d) <= work.offsets; i += hn::Lanes(d)) Score(d, work, fix, t.tt, i, out);
  const hn::CappedTag<std::int32_t, 1> d1;
  for (; i < work.offsets; ++i) Score(d1, work, fix, t.tt, i, out);
}

void Surfaces(GrayView frame1, GrayView frame2, const Query* queries, std::size_t count,
              const Params& params, float* out, void* workspace) {
  const Layout L(params);
  std::int32_t* base = static_cast<std::int32_t*>(workspace);
  Work work;
  work.w = L.w;
  work.half = L.half;
  work.side = L.side;
  work.span = L.span;
  work.groups = (L.w + kPack - 1) / kPack;
  work.flat = L.flat;
  work.plane = L.plane;
  work.offsets = params.surface_size();
  work.planes = base + L.planes_at();
  work.sums = base + L.sums_at();
  work.ww = base + L.ww_at();
  work.pieces = base + L.pieces_at();
  work.packed = base + L.row_at();
  work.spare = reinterpret_cast<std::uint8_t*>(base + L.bytes_at());
  work.image_end = frame2.row(frame2.stride >= 0 ? frame2.height - 1 : 0) + frame2.width;
  // Slack that whole vectors read but nothing writes: zero, so no lane sees indeterminate data.
  for (int g = 0; g < work.groups; ++g)
    std::memset(work.planes + g * L.plane + L.flat, 0, (L.plane - L.flat) * sizeof(std::int32_t));
  std::memset(work.pieces, 0, L.pieces * sizeof(std::int32_t));
  std::memset(work.packed, 0, L.row * sizeof(std::int32_t));
  std::memset(work.spare, 0, kRowBytes);
  const Packer packer(work);

  for (std::size_t q = 0; q < count; ++q) {
    const Query& query = queries[q];
    const TemplateSums t = packer.PackTemplate(frame1, query);
    const int x0 = query.search_x - L.s - L.half, y0 = query.search_y - L.s - L.half;
    packer.PackRegion(frame2.row(y0) + x0, frame2.stride);
    WindowSquares(work, packer);
    Correlate(work);
    Scores(work, t, out + q * work.offsets);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace sightline::correlation_kernel::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sightline::correlation_kernel::simd {

HWY_EXPORT(Surfaces);

std::size_t workspace_bytes(const Params& params) noexcept { return Layout(params).total_bytes(); }

void surfaces(GrayView frame1, GrayView frame2, std::span<const Query> queries,
              const Params& params, float* out, void* workspace) noexcept {
  if (queries.empty()) return;
  HWY_DYNAMIC_DISPATCH(Surfaces)
  (frame1, frame2, queries.data(), queries.size(), params, out, workspace);
}

}  // namespace sightline::correlation_kernel::simd
#endif
