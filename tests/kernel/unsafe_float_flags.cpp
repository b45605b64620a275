// Compiled by check_refused.cmake with -ffast-math or -ffinite-math-only: the kernel must refuse
// (build_checks.hpp), because those flags let the compiler delete its NaN/Inf safety checks.
#include "maif/kernel/paif.hpp"

int main() {
  const maif::kernel::Paif<float, 7> paif(maif::kernel::PaifParameters<float, 7>{},
                                          maif::kernel::panda_joint_limits<float>());
  return paif.parameters().dt > 0.0f ? 0 : 1;
}
