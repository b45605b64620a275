#pragma once
// The central finite difference the trainer's gradient tests compare analytic gradients against.

namespace maif::test {

// d f / d v at the current v by a central difference (step 1e-6); v is restored afterwards.
template <class F>
double central_difference(double& v, F f) {
  const double saved = v, h = 1e-6;
  v = saved + h;
  const double up = f();
  v = saved - h;
  const double down = f();
  v = saved;
  return (up - down) / (2 * h);
}

}  // namespace maif::test
