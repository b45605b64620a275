// maif-random-model --architecture NAME --seed S --out FILE.safetensors
//
// A test fixture, not a product: writes an MVAE model file of a named architecture (architecture.hpp)
// whose weights are the trainer's seeded He initialisation plus small seeded random biases (zero biases
// would leave the bias paths of the kernel untested), and whose metadata (normalisation statistics,
// Sigma_q, Sigma_v) are seeded plausible values, a few Sigma_v pixels exactly 0 as in real data
// (background pixels that never change). Written through nets' own writer, so the file is exactly what
// `maif train` produces in format. Same arguments -> same bytes.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "maif/nets/model_io.hpp"
#include "maif/nets/random.hpp"

int main(int argc, char** argv) {
  CLI::App app{"maif-random-model: a randomly initialised MVAE model file (test fixture)"};
  std::string name, out;
  std::uint64_t seed = 1;
  app.add_option("--architecture", name, "architecture name: " + maif::nets::known_architectures())->required();
  app.add_option("--seed", seed, "seed of every random draw");
  app.add_option("--out", out, "output .safetensors file")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    maif::nets::Architecture arch{};
    if (!maif::nets::find_architecture(name, arch)) {
      std::fprintf(stderr, "maif-random-model: unknown architecture '%s' (%s)\n", name.c_str(),
                   maif::nets::known_architectures().c_str());
      return 1;
    }
    maif::nets::TrainedModel m{maif::nets::make_mvae<float>(arch, seed), {}, "random-init", {}};
    maif::nets::Rng rng(maif::nets::mix_key(seed, 0xb1a5, 0));
    auto uniform = [&](double lo, double hi) { return static_cast<float>(lo + (hi - lo) * rng.uniform()); };
    for (auto* net : m.model.networks())
      for (auto& layer : net->layers)
        for (Eigen::Index i = 0; i < layer.bias.size(); ++i) layer.bias[i] = uniform(-0.1, 0.1);
    maif::nets::Normalisation& s = m.normalisation;
    for (int j = 0; j < 7; ++j) {
      s.q_mean[j] = uniform(-0.5, 0.5);
      s.q_std[j] = uniform(0.2, 1.0);
      s.sigma_q[j] = s.q_std[j] * s.q_std[j];
    }
    s.image_mean = uniform(0.1, 0.3);
    s.image_std = uniform(0.1, 0.3);
    s.sigma_v.resize(arch.image_size());
    for (std::size_t p = 0; p < s.sigma_v.size(); ++p) s.sigma_v[p] = p % 7 == 0 ? 0.0f : uniform(0.0, 0.2);
    m.training = {{"fixture", "maif-random-model"}, {"seed", seed}};
    maif::nets::save_model(out, m);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maif-random-model: %s\n", e.what());
    return 1;
  }
  return 0;
}
