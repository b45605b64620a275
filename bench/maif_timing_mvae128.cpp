// maif_timing.hpp for mvae128: the trained model when maif-bench was configured with it
// (MAIF_BENCH_TRAINED_MVAE128), else the seeded random fixture (the cost does not depend on the values).
#include <stdexcept>

#include "maif_timing_rig.hpp"
#ifdef MAIF_BENCH_TRAINED_MVAE128
#include "maif/model/mvae128.hpp"
using MvaeModel = maif::model::mvae128;
using MvaeModel8 = maif::model::mvae128_q8;  // its int8 form (maif-codegen --quantize int16,int8)
#define MAIF_BENCH_HAVE_INT8 1
#else
#include "maif/model/mvae128_random.hpp"
using MvaeModel = maif::model::mvae128_random;
#endif

namespace maif::bench {

using namespace timing;

TimedModel mvae128_model() {
  TimedModel m = timed_model<MvaeModel>();
#ifdef MAIF_BENCH_HAVE_INT8
  m.has_int8 = true;
#endif
  return m;
}

StepTimes time_mvae128(TimedScalar scalar, TimedPath path, int steps, int visual_period, double& checksum) {
  const bool fast = path == TimedPath::fast;
  switch (scalar) {
    case TimedScalar::float32:
      return fast ? time_maif<float, MvaeModel, DecoderPath::fast>(steps, visual_period, checksum)
                  : time_maif<float, MvaeModel, DecoderPath::reference>(steps, visual_period, checksum);
    case TimedScalar::q15_16_int16:
      if constexpr (QuantizedMaifModel<MvaeModel>) {
        return fast ? time_maif<Q15_16, MvaeModel, DecoderPath::fast>(steps, visual_period, checksum)
                    : time_maif<Q15_16, MvaeModel, DecoderPath::reference>(steps, visual_period, checksum);
      }
      break;
    case TimedScalar::q15_16_int8:
#ifdef MAIF_BENCH_HAVE_INT8
      if (fast) return time_maif<Q15_16, MvaeModel8, DecoderPath::fast>(steps, visual_period, checksum);
#endif
      break;
  }
  throw std::invalid_argument("maif-bench: this mvae128 build has no such fixed-point form or path");
}

KernelDecoding decode_mvae128(const float* z, const float* w_v, const float* w_q) {
  return decode<MvaeModel>(z, w_v, w_q);
}

}  // namespace maif::bench
