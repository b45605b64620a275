// The self-test of check_shared_weak.cmake (tests/golden/CMakeLists.txt compiles this file twice, at
// -O0 and at -O2): one inline function with floating-point arithmetic, emitted as a weak symbol in both
// objects with different code, which the check must report.
namespace maif::weak_probe {

inline float dot(const float* a, const float* b, int n) {
  float s = 0.0f;
  for (int i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

}  // namespace maif::weak_probe

#ifndef MAIF_WEAK_PROBE_ENTRY
#error "MAIF_WEAK_PROBE_ENTRY names this copy's entry point"
#endif
// A distinct strong entry per copy takes the inline function's address, so each object emits it.
extern "C" float (*MAIF_WEAK_PROBE_ENTRY())(const float*, const float*, int) { return &maif::weak_probe::dot; }
