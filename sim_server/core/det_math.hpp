#pragma once
// Transcendental functions for the sim path whose results do not depend on the CPU.
//
// glibc's sin/cos/atan2/... pick an implementation per CPU at load time (FMA or not) and differ
// between architectures in the last bit, which is enough to make a replay diverge after a few
// thousand ticks. These wrap SLEEF's deterministic scalar functions ("cinz": the same code, no
// fused multiply-add, on every architecture; "purec": plain C, no vector dispatch): the 3.5-ULP
// variants (u35; exp and pow exist only as u10): as deterministic as the 1-ULP ones and much
// cheaper (bench/math_ab_bench.sh). sqrt and + - * / are exact IEEE operations, no wrapper.
//
// The sim path (core, physics, tuning, replay, driver, track geometry) calls det::sin etc., never
// std::sin; tests/determinism/libm_symbol_scan.sh keeps it so. The build also defines
// EIGEN_DONT_VECTORIZE (CMakeLists.txt): Eigen's SIMD reductions round differently per vector width.
// Configuring with -DTUNESIM_LIBM_MATH=ON maps these back to libm and lets Eigen vectorize again,
// only to measure what determinism costs (bench/math_ab_bench.sh).
#include <cmath>

#ifndef TUNESIM_LIBM_MATH
#include <sleef.h>
#endif

namespace tunesim::det {

struct SinCos {
  double sin;
  double cos;
};

#ifndef TUNESIM_LIBM_MATH
constexpr const char* kMathSource = "sleef-cinz-purec-u35+eigen-scalar";
inline double sin(double x) { return Sleef_cinz_sind1_u35purec(x); }
inline double cos(double x) { return Sleef_cinz_cosd1_u35purec(x); }
inline SinCos sincos(double x) {
  const Sleef_double_2 r = Sleef_cinz_sincosd1_u35purec(x);
  return {r.x, r.y};
}
inline double tan(double x) { return Sleef_cinz_tand1_u35purec(x); }
inline double atan(double x) { return Sleef_cinz_atand1_u35purec(x); }
inline double atan2(double y, double x) { return Sleef_cinz_atan2d1_u35purec(y, x); }
inline double asin(double x) { return Sleef_cinz_asind1_u35purec(x); }
inline double acos(double x) { return Sleef_cinz_acosd1_u35purec(x); }
inline double exp(double x) { return Sleef_cinz_expd1_u10purec(x); }
inline double log(double x) { return Sleef_cinz_logd1_u35purec(x); }
inline double pow(double x, double y) { return Sleef_cinz_powd1_u10purec(x, y); }
#else
constexpr const char* kMathSource = "libm+eigen-simd";
inline double sin(double x) { return std::sin(x); }
inline double cos(double x) { return std::cos(x); }
inline SinCos sincos(double x) { return {std::sin(x), std::cos(x)}; }
inline double tan(double x) { return std::tan(x); }
inline double atan(double x) { return std::atan(x); }
inline double atan2(double y, double x) { return std::atan2(y, x); }
inline double asin(double x) { return std::asin(x); }
inline double acos(double x) { return std::acos(x); }
inline double exp(double x) { return std::exp(x); }
inline double log(double x) { return std::log(x); }
inline double pow(double x, double y) { return std::pow(x, y); }
#endif

}  // namespace tunesim::det
