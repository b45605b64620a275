#pragma once
// Build-mode checks every kernel header includes first. The kernels' fault detection (a NaN or Inf
// sensor value, goal or image holds the last safe torque, torque_safety.hpp) rests on IEEE
// comparisons and isfinite(): under -ffast-math or -ffinite-math-only the compiler may assume that no
// value is ever NaN or Inf and remove those checks, so that a NaN input gives a NaN torque and no
// fault. Such a build is refused rather than silently unsafe. (-ffp-contract=fast, GCC's default, is
// allowed: it only changes rounding; the golden build pins it off, see data/golden/README.md.)
#if defined(__FAST_MATH__)
#error "maif kernel: -ffast-math removes the NaN/Inf safety checks; build without it"
#endif
#if defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__
#error "maif kernel: -ffinite-math-only removes the NaN/Inf safety checks; build without it"
#endif
