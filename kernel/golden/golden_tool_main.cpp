// maif-golden: records and checks the golden traces (golden_tool.hpp) with the models this build links.
#include "golden_tool.hpp"
#include "maif/model/fixture32.h"
#ifdef MAIF_GOLDEN_HAS_MVAE128
#include "maif/model/mvae128.h"
#endif

int main(int argc, char** argv) {
  const maif_model* models[] = {
      &maif_model_fixture32,
#ifdef MAIF_GOLDEN_HAS_MVAE128
      &maif_model_mvae128,
#endif
  };
  return maif::golden::golden_main(argc, argv, models, sizeof models / sizeof models[0], "maif-golden");
}
