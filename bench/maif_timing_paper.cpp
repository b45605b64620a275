// maif_timing.hpp for the paper's architecture (the seeded random fixture paper_random).
#include "maif/model/paper_random.hpp"
#include "maif_timing_rig.hpp"

namespace maif::bench {

using namespace timing;
using PaperModel = maif::model::paper_random;

TimedModel paper_model() { return timed_model<PaperModel>(); }

StepTimes time_paper(TimedPath path, int steps, int visual_period, double& checksum) {
  return path == TimedPath::fast ? time_maif<float, PaperModel, DecoderPath::fast>(steps, visual_period, checksum)
                                 : time_maif<float, PaperModel, DecoderPath::reference>(steps, visual_period, checksum);
}

KernelDecoding decode_paper(const float* z, const float* w_v, const float* w_q) {
  return decode<PaperModel>(z, w_v, w_q);
}

}  // namespace maif::bench
