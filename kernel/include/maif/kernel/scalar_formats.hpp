#pragma once
// The number formats a controller uses besides its signal scalar T, and the product that moves
// between them. For float and double every format is T itself and multiply_as is `a * b`, so the
// floating-point kernels compute exactly what they computed before these names existed (the golden
// traces did not change). A fixed-point T (fixed_point.hpp, q_formats.hpp) gives each its own format:
//
//   StepConstant<T>      dt and the per-step constants formed from it (dt k_a, dtau_max dt, a filter's
//                        dt / (tau + dt)): small numbers that need many fraction bits, so that
//                        dt = 0.001 is not rounded to 0.00100708 as it is in Q15.16;
//   IntegratorScalar<T>  states that integrate small per-step increments (PAIF's beliefs, BPC's goal
//                        filter): finer than T so that an increment dt x rate below T's LSB does not
//                        round to zero and freeze the integrator short of its goal.
//   DecoderCotangent<T>  the cotangents of the integer decoders' VJP (maif_fixed.hpp): a format
//                        finer than T for the small joint and pixel errors the VJP carries.
//
// A specialisation of ScalarFormats<T> names the three types; multiply_as<R>(a, b) is the product a * b
// delivered in R (for fixed point: one 64-bit product, rounded once).
#include <type_traits>

namespace maif::kernel {

template <class T>
struct ScalarFormats {
  using StepConstant = T;
  using Integrator = T;
  using DecoderCotangent = T;
};

template <class T>
using StepConstant = typename ScalarFormats<T>::StepConstant;
template <class T>
using IntegratorScalar = typename ScalarFormats<T>::Integrator;
template <class T>
using DecoderCotangent = typename ScalarFormats<T>::DecoderCotangent;

// The generic product; Fixed has its own overload (fixed_point.hpp).
template <class R, class A, class B>
  requires(std::is_same_v<R, A> && std::is_same_v<R, B>)
constexpr R multiply_as(A a, B b) {
  return a * b;
}

}  // namespace maif::kernel
