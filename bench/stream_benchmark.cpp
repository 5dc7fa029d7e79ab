// The machine's measured peaks, the ceilings of the solver benchmark's roofline:
//  - memory bandwidth: a STREAM-style triad a[i] = b[i] + s c[i] over three float arrays of
//    256 MiB each (far beyond the caches), 1 and 2 OpenMP threads. `bytes/s` counts the 3 arrays
//    the program moves (12 B per element, STREAM's convention); with ordinary stores the cache
//    also reads a before writing it (write-allocate), so the memory bus carries 16 B per element,
//    counted in `bus_bytes/s`. `triad_nt` uses non-temporal (streaming) stores, which skip the
//    write-allocate read: there both counters agree on 12 B per element.
//  - arithmetic peak: float FMA throughput with 12 independent vector accumulators (more than
//    2 FMA pipes x 4-5 cycles of latency), per vector width the build offers (128-bit xmm and
//    256-bit ymm with FMA; 512-bit zmm when the build targets AVX-512), 1 and 2 threads, as
//    FLOP/s with one FMA = 2 flops.
//  - division throughput (WENO5 divides 8 times per axis and point), as lane divisions per second.
// Built for the target CPU (HJZONES_ARCH, default native): without FMA only the triads are
// compiled.
#include <cstddef>
#include <cstdint>

#include <benchmark/benchmark.h>
#include <immintrin.h>
#include <omp.h>

#include "hjzones/aligned_array.hpp"

namespace {

constexpr std::size_t array_bytes = std::size_t(256) << 20;
constexpr std::size_t elements = array_bytes / sizeof(float);

struct TriadArrays {
  hjzones::AlignedArray<float> a{elements}, b{elements}, c{elements};
  TriadArrays() {
    // First touch with the benchmark's static schedule (one NUMA node here, but harmless).
    float* pa = a.data();
    float* pb = b.data();
    float* pc = c.data();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < elements; ++i) {
      pa[i] = 0.0f;
      pb[i] = 1.0f;
      pc[i] = 2.0f;
    }
  }
};

TriadArrays& arrays() {
  static TriadArrays t;
  return t;
}

void set_bandwidth(benchmark::State& state, double program_bytes, double bus_bytes) {
  const double it = double(state.iterations());
  state.counters["bytes/s"] = benchmark::Counter(program_bytes * it, benchmark::Counter::kIsRate,
                                                 benchmark::Counter::kIs1000);
  state.counters["bus_bytes/s"] =
      benchmark::Counter(bus_bytes * it, benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
}

void bm_triad(benchmark::State& state) {
  const int threads = int(state.range(0));
  TriadArrays& t = arrays();
  float* a = t.a.data();
  const float* b = t.b.data();
  const float* c = t.c.data();
  const float s = 3.0f;
  for (auto _ : state) {
#pragma omp parallel for simd num_threads(threads) schedule(static)
    for (std::size_t i = 0; i < elements; ++i) a[i] = b[i] + s * c[i];
    benchmark::ClobberMemory();
  }
  set_bandwidth(state, 3.0 * array_bytes, 4.0 * array_bytes);
}

#ifdef __AVX__
void bm_triad_nt(benchmark::State& state) {
  const int threads = int(state.range(0));
  TriadArrays& t = arrays();
  float* a = t.a.data();
  const float* b = t.b.data();
  const float* c = t.c.data();
  const __m256 s = _mm256_set1_ps(3.0f);
  const std::int64_t blocks = std::int64_t(elements / 8);
  for (auto _ : state) {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::int64_t j = 0; j < blocks; ++j) {
      const __m256 vb = _mm256_load_ps(b + 8 * j), vc = _mm256_load_ps(c + 8 * j);
      _mm256_stream_ps(a + 8 * j, _mm256_add_ps(vb, _mm256_mul_ps(s, vc)));
    }
    _mm_sfence();
    benchmark::ClobberMemory();
  }
  set_bandwidth(state, 3.0 * array_bytes, 3.0 * array_bytes);
}
#endif

// FMA throughput: acc_k <- acc_k * m + d for 12 independent accumulators, `rounds` times: with
// the 2 constants, 14 of the 16 vector registers of AVX2 (16 would spill), and more than the
// 2 pipes x 4-5 cycles of FMA latency that hide it.
// m < 1 keeps the values bounded and normal (they converge to d / (1 - m)).
constexpr int accumulators = 12;
constexpr std::int64_t rounds = std::int64_t(1) << 22;

template <class W>
void bm_fma(benchmark::State& state) {
  using V = typename W::V;
  const int threads = int(state.range(0));
  constexpr int lanes = int(sizeof(V) / sizeof(float));
  float result = 0;
  for (auto _ : state) {
#pragma omp parallel num_threads(threads) reduction(+ : result)
    {
      const V m = W::set1(0.999999f), d = W::set1(1e-7f);
      V acc[accumulators];
      for (int k = 0; k < accumulators; ++k) acc[k] = W::set1(float(k + omp_get_thread_num()));
      for (std::int64_t r = 0; r < rounds; ++r)
        for (int k = 0; k < accumulators; ++k) acc[k] = W::fma(acc[k], m, d);
      for (int k = 0; k < accumulators; ++k) result += W::sum(acc[k]);
    }
    benchmark::DoNotOptimize(result);
  }
  const double flops = 2.0 * lanes * accumulators * double(rounds) * threads;
  state.counters["FLOP/s"] =
      benchmark::Counter(flops * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["lanes"] = lanes;
}

// Division throughput, the other ceiling of WENO5 (8 divisions per axis and point):
// acc_k <- d / acc_k, 12 independent chains (x, d/x, x, ...: bounded, normal). DIV/s counts
// one lane's division as 1.
template <class W>
void bm_div(benchmark::State& state) {
  using V = typename W::V;
  const int threads = int(state.range(0));
  constexpr int lanes = int(sizeof(V) / sizeof(float));
  constexpr std::int64_t div_rounds = rounds / 8;
  float result = 0;
  for (auto _ : state) {
#pragma omp parallel num_threads(threads) reduction(+ : result)
    {
      const V d = W::set1(2.0f);
      V acc[accumulators];
      for (int k = 0; k < accumulators; ++k) acc[k] = W::set1(float(k + omp_get_thread_num() + 1));
      for (std::int64_t r = 0; r < div_rounds; ++r)
        for (int k = 0; k < accumulators; ++k) acc[k] = W::div(d, acc[k]);
      for (int k = 0; k < accumulators; ++k) result += W::sum(acc[k]);
    }
    benchmark::DoNotOptimize(result);
  }
  const double divs = double(lanes) * accumulators * double(div_rounds) * threads;
  state.counters["DIV/s"] =
      benchmark::Counter(divs * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["lanes"] = lanes;
}

// One vector width: its type, broadcast, fused multiply-add, division and horizontal sum.
#ifdef __FMA__
struct Xmm128 {
  using V = __m128;
  static V set1(float x) { return _mm_set1_ps(x); }
  static V fma(V a, V b, V c) { return _mm_fmadd_ps(a, b, c); }
  static V div(V a, V b) { return _mm_div_ps(a, b); }
  static float sum(V v) {
    alignas(16) float f[4];
    _mm_store_ps(f, v);
    return f[0] + f[1] + f[2] + f[3];
  }
};
struct Ymm256 {
  using V = __m256;
  static V set1(float x) { return _mm256_set1_ps(x); }
  static V fma(V a, V b, V c) { return _mm256_fmadd_ps(a, b, c); }
  static V div(V a, V b) { return _mm256_div_ps(a, b); }
  static float sum(V v) {
    return Xmm128::sum(_mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1)));
  }
};
#endif
#ifdef __AVX512F__
struct Zmm512 {
  using V = __m512;
  static V set1(float x) { return _mm512_set1_ps(x); }
  static V fma(V a, V b, V c) { return _mm512_fmadd_ps(a, b, c); }
  static V div(V a, V b) { return _mm512_div_ps(a, b); }
  // Through memory, not _mm512_reduce_add_ps: GCC 12's version of that intrinsic reads an
  // _mm256_undefined_pd() value and trips -Wuninitialized inside avx512fintrin.h (GCC PR 105593).
  static float sum(V v) {
    alignas(64) float f[16];
    _mm512_store_ps(f, v);
    float s = 0;
    for (float x : f) s += x;
    return s;
  }
};
#endif

}  // namespace

BENCHMARK(bm_triad)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(0.5);
#ifdef __AVX__
BENCHMARK(bm_triad_nt)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(0.5);
#endif
#define HJZ_PEAK(fn, W, name)         \
  BENCHMARK_TEMPLATE(fn, W)           \
      ->Name(name)                    \
      ->Arg(1)                        \
      ->Arg(2)                        \
      ->UseRealTime()                 \
      ->Unit(benchmark::kMillisecond) \
      ->MinTime(0.3)
#ifdef __FMA__
HJZ_PEAK(bm_fma, Xmm128, "bm_fma/xmm128");
HJZ_PEAK(bm_fma, Ymm256, "bm_fma/ymm256");
HJZ_PEAK(bm_div, Xmm128, "bm_div/xmm128");
HJZ_PEAK(bm_div, Ymm256, "bm_div/ymm256");
#endif
#ifdef __AVX512F__
HJZ_PEAK(bm_fma, Zmm512, "bm_fma/zmm512");
HJZ_PEAK(bm_div, Zmm512, "bm_div/zmm512");
#endif

BENCHMARK_MAIN();
