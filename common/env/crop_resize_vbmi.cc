// CropResizer's AVX-512 VBMI path, in a unit of its own compiled with -mavx512vbmi and
// without -march=native (common/env/CMakeLists.txt), so a binary for any x86-64 carries it
// and takes it only where the CPU has it. Only plain types cross its boundary.
#include <immintrin.h>

#include "common/env/crop_resize.h"
#include "common/frame.h"

namespace camrl::env::isa_avx512vbmi {

void CropResize(const CropResizer::Table& t, const std::uint8_t* src, int stride,
                std::uint8_t* frame, float* tensor) {
  // The channel mean for a run of 16 outputs starting at channel phase 0, 1 or 2.
  __m512 mean[3];
  for (int phase = 0; phase < 3; ++phase) {
    alignas(64) float m[16];
    for (int e = 0; e < 16; ++e) m[e] = kChannelMean[(phase + e) % 3];
    mean[phase] = _mm512_load_ps(m);
  }
  const __m256i round = _mm256_set1_epi16(32);
  for (int y = 0; y < 64; ++y) {
    const std::uint8_t* r0 = src + static_cast<std::ptrdiff_t>(t.row[y]) * stride;
    const std::uint8_t* r1 = r0 + stride;
    const __m256i wy = _mm256_set1_epi16(t.wy[y]);
    std::uint8_t* out = frame + y * 192;
    for (int g = 0; g < 12; ++g) {
      const __m512i idx = _mm512_load_si512(t.idx[g]);
      const std::uint8_t* a = r0 + t.base[g];
      const std::uint8_t* b = r1 + t.base[g];
      __m512i pa = _mm512_permutex2var_epi8(_mm512_loadu_si512(a), idx, _mm512_loadu_si512(a + 64));
      __m512i pb = _mm512_permutex2var_epi8(_mm512_loadu_si512(b), idx, _mm512_loadu_si512(b + 64));
      __m512i pairs = _mm512_inserti64x4(pa, _mm512_castsi512_si256(pb), 1);
      __m512i h = _mm512_maddubs_epi16(pairs, _mm512_load_si512(t.wx[g]));  // 64 x value
      __m256i top = _mm512_castsi512_si256(h);
      __m256i bot = _mm512_extracti64x4_epi64(h, 1);
      __m256i v = _mm256_add_epi16(top, _mm256_mulhrs_epi16(_mm256_sub_epi16(bot, top), wy));
      v = _mm256_srli_epi16(_mm256_add_epi16(v, round), 6);
      __m128i bytes = _mm256_cvtepi16_epi8(v);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 16 * g), bytes);
      if (tensor != nullptr) {
        __m512 f = _mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(bytes));
        _mm512_storeu_ps(tensor + y * 192 + 16 * g, _mm512_sub_ps(f, mean[(16 * g) % 3]));
      }
    }
  }
}

}  // namespace camrl::env::isa_avx512vbmi
