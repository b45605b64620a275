// The kernels are scalar-generic: they compile and run with a scalar type that has no implicit
// conversion from double or int (as a fixed-point type would not), so any bare literal or mixed-type
// arithmetic in a kernel fails to compile here. The type wraps double, so its results must equal the
// double kernels' bit for bit.
#include <doctest/doctest.h>

#include <cmath>

#include "maif/kernel/kernel.hpp"

namespace {

class StrictScalar {
 public:
  constexpr StrictScalar() = default;
  constexpr explicit StrictScalar(double v) : v_(v) {}
  constexpr double value() const { return v_; }

  friend constexpr StrictScalar operator+(StrictScalar a, StrictScalar b) { return StrictScalar(a.v_ + b.v_); }
  friend constexpr StrictScalar operator-(StrictScalar a, StrictScalar b) { return StrictScalar(a.v_ - b.v_); }
  friend constexpr StrictScalar operator*(StrictScalar a, StrictScalar b) { return StrictScalar(a.v_ * b.v_); }
  friend constexpr StrictScalar operator/(StrictScalar a, StrictScalar b) { return StrictScalar(a.v_ / b.v_); }
  friend constexpr StrictScalar operator-(StrictScalar a) { return StrictScalar(-a.v_); }
  constexpr StrictScalar& operator+=(StrictScalar b) {
    v_ += b.v_;
    return *this;
  }
  friend constexpr bool operator<(StrictScalar a, StrictScalar b) { return a.v_ < b.v_; }
  friend constexpr bool operator>(StrictScalar a, StrictScalar b) { return a.v_ > b.v_; }
  friend bool isfinite(StrictScalar a) { return std::isfinite(a.v_); }  // found by ADL in the kernels

 private:
  double v_ = 0.0;
};

template <class T>
T from(double v) {
  return T(v);
}

template <class T, class Controller>
std::array<double, 7> run(const Controller& controller, typename Controller::State& state) {
  maif::kernel::JointSensors<T, 7> s{};
  controller.reset(state, s);
  maif::kernel::JointVector<T, 7> goal{};
  for (std::size_t i = 0; i < 7; ++i) goal[i] = from<T>(0.1 * static_cast<double>(i + 1));
  std::array<double, 7> tau{};
  for (int k = 0; k < 300; ++k) {
    for (std::size_t i = 0; i < 7; ++i) {
      s.q[i] = from<T>(0.0005 * k * static_cast<double>(i));
      s.qdot[i] = from<T>(0.5 * static_cast<double>(i));
    }
    const auto out = controller.step(state, s, goal);
    for (std::size_t i = 0; i < 7; ++i) {
      if constexpr (std::is_same_v<T, StrictScalar>) {
        tau[i] = out.torque[i].value();
      } else {
        tau[i] = out.torque[i];
      }
    }
  }
  return tau;
}

}  // namespace

TEST_CASE("kernels run with a strict scalar type (no implicit conversions) and match double exactly") {
  using namespace maif::kernel;
  using S = StrictScalar;
  const Paif<S, 7> paif_s(PaifParameters<S, 7>{}, panda_joint_limits<S>());
  const Paif<double, 7> paif_d(PaifParameters<double, 7>{}, panda_joint_limits<double>());
  const Bpc<S, 7> bpc_s(libfranka_joint_impedance<S>(), panda_joint_limits<S>());
  const Bpc<double, 7> bpc_d(libfranka_joint_impedance<double>(), panda_joint_limits<double>());
  PaifState<S, 7> ps;
  PaifState<double, 7> pd;
  BpcState<S, 7> bs;
  BpcState<double, 7> bd;
  CHECK(run<S>(paif_s, ps) == run<double>(paif_d, pd));
  CHECK(run<S>(bpc_s, bs) == run<double>(bpc_d, bd));
  CHECK(parameters_error(PaifParameters<S, 7>{}) == nullptr);
  CHECK(limits_error(panda_joint_limits<S>()) == nullptr);
}
