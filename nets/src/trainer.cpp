#include "maif/nets/trainer.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <utility>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "maif/nets/random.hpp"
#include "maif/nets/safetensors.hpp"

namespace maif::nets {
namespace {

constexpr std::uint64_t shuffle_stream = 0x5f1e, loss_stream = 0x1055;

void check_settings(const TrainSettings& s, std::size_t samples) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("train: " + m); };
  if (s.epochs < 1) fail("epochs must be >= 1");
  if (s.batch_size < 1) fail("batch size must be >= 1");
  if (s.threads < 1 || s.threads > 64) fail("threads must be in 1..64");
  if (!(s.validation_fraction > 0 && s.validation_fraction < 1)) fail("validation fraction must be in (0, 1)");
  if (!(s.adam.learning_rate > 0)) fail("learning rate must be > 0");
  if (!(s.adam.weight_decay >= 0)) fail("weight decay must be >= 0");
  if (!(s.adam.lr_gamma > 0 && s.adam.lr_gamma <= 1)) fail("lr gamma must be in (0, 1]");
  if (!(s.loss.kl_weight >= 0)) fail("KL weight must be >= 0");
  if (!(s.loss.modality_dropout >= 0 && s.loss.modality_dropout < 1)) fail("modality dropout must be in [0, 1)");
  if (!(s.loss.joint_input_noise_rad >= 0 && std::isfinite(s.loss.joint_input_noise_rad)))
    fail("joint input noise must be a finite value >= 0");
  if (!(s.loss.joint_input_noise_fraction >= 0 && s.loss.joint_input_noise_fraction <= 1))
    fail("joint input noise fraction must be in [0, 1]");
  if (!(s.loss.joint_input_noise_rad_max >= 0 && std::isfinite(s.loss.joint_input_noise_rad_max)))
    fail("joint input noise maximum must be a finite value >= 0");
  if (s.loss.joint_input_noise_rad_max > 0 && !(s.loss.joint_input_noise_rad > 0))
    fail("a joint input noise maximum needs a joint input noise (its minimum) > 0");
  if (s.loss.fusion_weight_from_joints && !s.architecture.precision_fused())
    fail("a fusion weight from the joints needs a precision-fusion architecture, " + std::string(s.architecture.name) +
         " sums");
  if (!s.init_path.empty() && s.init_sha256.empty()) fail("an initial model needs its SHA-256");
  if (s.fusion_only && !s.architecture.precision_fused())
    fail("fusion calibration needs a precision-fusion architecture, " + std::string(s.architecture.name) + " sums");
  if (s.fusion_only && s.init_path.empty()) fail("fusion calibration needs a trained model to start from (--init)");
  const auto fc_head = [](const NetworkDesc& n) { return n[n.count - 1].kind == LayerKind::fully_connected; };
  if (s.fusion_only && !(fc_head(s.architecture.visual_encoder) && fc_head(s.architecture.proprio_encoder)))
    fail("fusion calibration needs fully connected encoder heads (their output columns are the log-variances)");
  if (s.fusion_only && s.adam.weight_decay != 0) fail("fusion calibration needs weight decay 0 (it would move the frozen weights)");
  if (s.resume && s.checkpoint_path.empty()) fail("resume needs a checkpoint path");
  if (s.checkpoint_every_batches < 0) fail("checkpoint interval must be >= 0 batches");
  if (s.checkpoint_every_batches > 0 && s.checkpoint_path.empty()) fail("checkpoint interval needs a checkpoint path");
  if (samples < 4) fail("dataset has " + std::to_string(samples) + " samples, need at least 4");
}

Vector<float> pixel_weights(const Normalisation& n) {
  Vector<float> w(static_cast<Eigen::Index>(n.sigma_v.size()));
  for (Eigen::Index p = 0; p < w.size(); ++p) {
    const float one_plus_p = 1.0f + std::sqrt(n.sigma_v[static_cast<std::size_t>(p)]);
    w[p] = one_plus_p * one_plus_p;
  }
  return w;
}

// A fixed set of worker threads for the whole run (so per-thread scratch memory is reused):
// run(count, fn) calls fn(share, begin, end) for `threads` contiguous shares of [0, count), share 0
// on the calling thread, and returns when all are done (rethrowing the first share's exception).
class WorkerPool {
 public:
  explicit WorkerPool(int threads) : errors_(static_cast<std::size_t>(threads)) {
    for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { work(static_cast<std::size_t>(i)); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void run(std::size_t count, const std::function<void(std::size_t, std::size_t, std::size_t)>& fn) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = &fn;
      count_ = count;
      pending_ = workers_.size();
      ++generation_;
    }
    wake_.notify_all();
    execute(0);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
    for (auto& e : errors_)
      if (e) std::rethrow_exception(std::exchange(e, nullptr));
  }

 private:
  void execute(std::size_t share) {
    const std::size_t t = errors_.size();
    try {
      (*job_)(share, count_ * share / t, count_ * (share + 1) / t);
    } catch (...) {
      errors_[share] = std::current_exception();
    }
  }
  void work(std::size_t share) {
    std::uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      execute(share);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        --pending_;
      }
      done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::vector<std::exception_ptr> errors_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t, std::size_t, std::size_t)>* job_ = nullptr;
  std::size_t count_ = 0, pending_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
};

LossSums batch_loss(WorkerPool& pool, int threads, const Mvae<float>& model, const Dataset& data,
                    const Normalisation& norm, const Vector<float>& weights, const std::size_t* samples,
                    std::size_t count, const LossSettings& loss, std::uint64_t seed,
                    std::vector<MvaeGradients<float>>* thread_grads) {
  std::vector<LossSums> sums(static_cast<std::size_t>(threads));
  pool.run(count, [&](std::size_t t, std::size_t begin, std::size_t end) {
    if (begin == end) return;
    thread_local MvaeBatch<float> b;
    fill_batch(data, norm, samples + begin, end - begin, b);
    sums[t] = mvae_loss(model, weights, b, loss, seed, count, thread_grads ? &(*thread_grads)[t] : nullptr);
  });
  LossSums total;
  for (const LossSums& s : sums) total += s;
  return total;
}

void zero(MvaeGradients<float>& g) {
  for (auto& net : g)
    for (auto& l : net) {
      l.weight.setZero();
      l.bias.setZero();
    }
}

}  // namespace

TrainSplit split_dataset(std::size_t samples, double validation_fraction) {
  const auto n_val = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::llround(static_cast<double>(samples) * validation_fraction)));
  if (n_val >= samples) throw std::invalid_argument("train: validation split leaves no training samples");
  TrainSplit s;
  for (std::size_t i = 0; i < samples; ++i) (i < samples - n_val ? s.train : s.validation).push_back(i);
  return s;
}

MvaeBatch<float> make_batch(const Dataset& data, const Normalisation& norm, const std::size_t* samples,
                            std::size_t count) {
  MvaeBatch<float> b;
  fill_batch(data, norm, samples, count, b);
  return b;
}

void fill_batch(const Dataset& data, const Normalisation& norm, const std::size_t* samples, std::size_t count,
                MvaeBatch<float>& b) {
  const auto P = static_cast<Eigen::Index>(data.image_size());
  const auto n = static_cast<Eigen::Index>(count);
  b.image_input.resize(P, n);
  b.image_target.resize(P, n);
  b.joints.resize(7, n);
  b.sample_ids.clear();
  const float inv_std = 1.0f / norm.image_std;
  for (Eigen::Index j = 0; j < n; ++j) {
    const std::size_t i = samples[j];
    const std::uint8_t* img = data.image(i);
    for (Eigen::Index p = 0; p < P; ++p) {
      const float v = static_cast<float>(img[p]) / 255.0f;
      b.image_target(p, j) = v;
      b.image_input(p, j) = (v - norm.image_mean) * inv_std;
    }
    const float* q = data.joints(i);
    for (int k = 0; k < 7; ++k) b.joints(k, j) = (q[k] - norm.q_mean[k]) / norm.q_std[k];
    b.sample_ids.push_back(i);
  }
}

nlohmann::json settings_to_json(const TrainSettings& s) {
  nlohmann::json j = {{"architecture", std::string(s.architecture.name)},
          {"epochs", s.epochs},
          {"batch_size", s.batch_size},
          {"threads", s.threads},
          {"learning_rate", s.adam.learning_rate},
          {"weight_decay", s.adam.weight_decay},
          {"lr_step_epochs", s.adam.lr_step_epochs},
          {"lr_gamma", s.adam.lr_gamma},
          {"kl_weight", s.loss.kl_weight},
          {"reparameterise", s.loss.reparameterise},
          {"modality_dropout", s.loss.modality_dropout},
          {"joint_input_noise_rad", s.loss.joint_input_noise_rad},
          {"joint_input_noise_fraction", s.loss.joint_input_noise_fraction},
          {"validation_fraction", s.validation_fraction},
          {"seed", s.seed}};
  // Written only when set, so that the files of models trained before it existed keep their bytes.
  if (s.loss.joint_input_noise_rad_max > 0) j["joint_input_noise_rad_max"] = s.loss.joint_input_noise_rad_max;
  if (s.loss.fusion_weight_from_joints) j["fusion_weight_from_joints"] = true;
  if (!s.init_path.empty()) j["init_sha256"] = s.init_sha256;
  if (s.fusion_only) j["fusion_only"] = true;
  return j;
}

LossMeans evaluate_loss(const TrainedModel& m, const Dataset& data, const std::vector<std::size_t>& samples,
                        int threads) {
  const Vector<float> w = pixel_weights(m.normalisation);
  WorkerPool pool(threads);
  LossSums total;
  constexpr std::size_t chunk = 256;  // bounds memory on large validation sets
  for (std::size_t begin = 0; begin < samples.size(); begin += chunk) {
    const std::size_t count = std::min(chunk, samples.size() - begin);
    total += batch_loss(pool, threads, m.model, data, m.normalisation, w, samples.data() + begin, count,
                        LossSettings{}, 0, nullptr);
  }
  return loss_means(total, m.model.arch, 0.0);
}

namespace {

// TrainSettings::fusion_only: zero every gradient but the encoders' last layers' log-variance outputs
// (weights are [in, out]; the outputs past the first latent_size values are logvar and logscale).
void keep_fusion_gradients(MvaeGradients<float>& g, const Architecture& arch) {
  const Eigen::Index L = static_cast<Eigen::Index>(arch.latent_size());
  for (std::size_t n = 0; n < g.size(); ++n)
    for (std::size_t l = 0; l < g[n].size(); ++l) {
      const bool encoder_head = (n == 0 || n == 1) && l + 1 == g[n].size();  // enc_v, enc_q (Mvae::networks)
      if (!encoder_head) {
        g[n][l].weight.setZero();
        g[n][l].bias.setZero();
        continue;
      }
      g[n][l].weight.leftCols(L).setZero();
      g[n][l].bias.head(L).setZero();
    }
}

}  // namespace

Mvae<float> fine_tuning_start(Mvae<float> init, const Architecture& arch, const std::string& what) {
  if (init.arch.name == arch.name) return init;
  const auto fail = [&] {
    throw std::invalid_argument("train: cannot fine-tune " + std::string(arch.name) + " from " + what +
                                ", a model of architecture " + std::string(init.arch.name));
  };
  // precision -> precision_sensor: the same shapes, the second output block read as logscale_q.
  const bool to_sensor = init.arch.fusion == Fusion::precision && arch.fusion == Fusion::precision_sensor;
  if (!(init.arch.fusion == Fusion::precision && arch.fusion == Fusion::precision_noise) && !to_sensor) fail();
  Mvae<float> grown = make_mvae<float>(arch, 0);
  const auto from = init.networks();
  const auto to = grown.networks();
  for (std::size_t n = 0; n < from.size(); ++n) {
    if (from[n]->layers.size() != to[n]->layers.size()) fail();
    for (std::size_t l = 0; l < from[n]->layers.size(); ++l) {
      const LayerParameters<float>& a = from[n]->layers[l];
      LayerParameters<float>& b = to[n]->layers[l];
      const bool widened = !to_sensor && to[n] == &grown.enc_q && l + 1 == to[n]->layers.size();
      if (!widened) {
        if (a.weight.rows() != b.weight.rows() || a.weight.cols() != b.weight.cols() || a.bias.size() != b.bias.size())
          fail();
        b = a;
        continue;
      }
      const Eigen::Index L = static_cast<Eigen::Index>(arch.latent_size());
      if (a.weight.rows() != b.weight.rows() || a.weight.cols() != 2 * L || b.weight.cols() != 3 * L) fail();
      b.weight.setZero();
      b.bias.setZero();
      b.weight.leftCols(2 * L) = a.weight;  // [in, out]: mu_q and logvar_q kept
      b.bias.head(2 * L) = a.bias;
    }
  }
  return grown;
}

TrainResult train(const Dataset& data, const TrainSettings& s, const TrainCallbacks& callbacks) {
  check_settings(s, data.size());
  const Architecture& arch = s.architecture;
  if (!architecture_is_consistent(arch))
    throw std::invalid_argument("train: architecture '" + std::string(arch.name) + "' is inconsistent");
  if (data.height != arch.image_height || data.width != arch.image_width)
    throw DatasetError("train: dataset images are " + std::to_string(data.height) + "x" + std::to_string(data.width) +
                       ", architecture " + std::string(arch.name) + " needs " + std::to_string(arch.image_height) + "x" +
                       std::to_string(arch.image_width));
  const TrainSplit split = split_dataset(data.size(), s.validation_fraction);

  Checkpoint state{TrainedModel{make_mvae<float>(arch, s.seed), compute_normalisation(data, split.train),
                                data.sha256, {}},
                   {}, 0, 0, {}, 0};
  state.adam = make_adam_state(state.trained.model);
  // The image decoder predicts intensities: start its output at the training images' mean.
  state.trained.model.dec_v.layers.back().bias.setConstant(state.trained.normalisation.image_mean);
  if (!s.init_path.empty()) {  // fine-tuning: the given weights, and the normalisation they were trained with
    // The file's own architecture: this one (which may be a test's unnamed one), or a named one to grow.
    const SafetensorsFile file = read_safetensors(s.init_path);
    const auto name = file.metadata.find("architecture");
    const bool same = name != file.metadata.end() && name->second == arch.name;
    TrainedModel init = model_from_safetensors(file, s.init_path, same ? &arch : nullptr);
    state.trained.model = fine_tuning_start(std::move(init.model), arch, s.init_path);
    state.trained.normalisation = std::move(init.normalisation);
  }
  state.trained.training = settings_to_json(s);  // what a checkpoint within the first epoch is checked by
  if (s.resume && std::filesystem::exists(s.checkpoint_path)) {
    state = load_checkpoint(s.checkpoint_path, &arch);
    // A resumed run must continue the same run: every setting but the epoch count must agree.
    const nlohmann::json now = settings_to_json(s);
    const nlohmann::json& was = state.trained.training;
    for (auto it = now.begin(); it != now.end(); ++it) {
      const std::string key = it.key();
      if (key == "epochs") continue;
      const auto found = was.find(key);
      if (found == was.end() || *found != it.value())
        throw std::invalid_argument("train: cannot resume " + s.checkpoint_path + ": setting '" + key + "' was " +
                                    (found == was.end() ? std::string("absent") : found->dump()) + ", now " +
                                    it.value().dump());
    }
    if (state.trained.dataset_sha256 != data.sha256)
      throw std::invalid_argument("train: checkpoint was trained on dataset " + state.trained.dataset_sha256 +
                                  ", this dataset is " + data.sha256);
  }
  state.trained.camera_supersampling = camera_supersampling(data);  // the camera the model learns to see
  state.trained.hand = hand_attached(data);                          // and the arm it sees

  const Vector<float> weights = pixel_weights(state.trained.normalisation);
  LossSettings loss = s.loss;  // the joint-noise augmentation in normalised units of this normalisation
  for (std::size_t k = 0; k < loss.joint_input_noise_scale.size(); ++k)
    loss.joint_input_noise_scale[k] = 1.0 / static_cast<double>(state.trained.normalisation.q_std[k]);
  const auto batch = static_cast<std::size_t>(s.batch_size);
  const std::size_t batches = (split.train.size() + batch - 1) / batch;
  std::vector<MvaeGradients<float>> thread_grads(static_cast<std::size_t>(s.threads),
                                                 zero_gradients(state.trained.model));
  MvaeGradients<float> grads = zero_gradients(state.trained.model);
  TrainResult result;
  WorkerPool pool(s.threads);
  using clock = std::chrono::steady_clock;
  const auto run_start = clock::now();
  std::size_t batches_run = 0;
  const std::size_t batches_total = batches * static_cast<std::size_t>(s.epochs - std::min(s.epochs, state.epochs_done)) -
                                    (state.epochs_done < s.epochs ? state.batches_done : 0);

  if (state.batches_done >= batches)
    throw std::invalid_argument("train: checkpoint " + s.checkpoint_path + " is at batch " +
                                std::to_string(state.batches_done) + " of an epoch of " + std::to_string(batches));
  for (int epoch = state.epochs_done; epoch < s.epochs; ++epoch) {
    const auto epoch_start = clock::now();
    std::vector<std::size_t> order = split.train;
    Rng rng(mix_key(s.seed, shuffle_stream, static_cast<std::uint64_t>(epoch)));
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    const double lr = scheduled_learning_rate(s.adam, epoch);
    const std::uint64_t loss_seed = mix_key(s.seed, loss_stream, static_cast<std::uint64_t>(epoch));
    // A checkpoint from the middle of this epoch: its batches are done, their losses summed.
    const std::size_t first_batch = epoch == state.epochs_done ? state.batches_done : 0;
    LossSums epoch_sums = first_batch ? state.epoch_sums : LossSums{};
    double running_total = first_batch ? state.running_loss : 0;
    for (std::size_t b = first_batch; b < batches; ++b) {
      const std::size_t begin = b * batch, count = std::min(batch, order.size() - begin);
      for (auto& g : thread_grads) zero(g);
      const LossSums sums = batch_loss(pool, s.threads, state.trained.model, data, state.trained.normalisation,
                                       weights, order.data() + begin, count, loss, loss_seed, &thread_grads);
      zero(grads);
      for (const auto& g : thread_grads) add_gradients(grads, g);  // fixed order: thread 0, 1, ...
      if (s.fusion_only) keep_fusion_gradients(grads, arch);
      adam_step(state.trained.model, grads, state.adam, s.adam, lr);
      epoch_sums += sums;
      running_total += loss_means(sums, arch, s.loss.kl_weight).total;
      ++batches_run;
      const auto every = static_cast<std::size_t>(s.checkpoint_every_batches);
      if (every > 0 && (b + 1) % every == 0 && b + 1 < batches) {
        state.batches_done = b + 1;
        state.epoch_sums = epoch_sums;
        state.running_loss = running_total;
        save_checkpoint(s.checkpoint_path, state);
      }
      if (callbacks.on_batch) {
        const double elapsed = std::chrono::duration<double>(clock::now() - run_start).count();
        TrainProgress p{epoch, s.epochs, b + 1, batches, running_total / static_cast<double>(b + 1),
                        static_cast<double>(batches_run * batch) / std::max(elapsed, 1e-9),
                        elapsed / static_cast<double>(batches_run) * static_cast<double>(batches_total - batches_run)};
        callbacks.on_batch(p);
      }
    }
    EpochReport report{epoch, lr, loss_means(epoch_sums, arch, s.loss.kl_weight),
                       evaluate_loss(state.trained, data, split.validation, s.threads), 0};
    report.seconds = std::chrono::duration<double>(clock::now() - epoch_start).count();
    state.epochs_done = epoch + 1;
    state.batches_done = 0;
    state.epoch_sums = {};
    state.running_loss = 0;
    nlohmann::json info = settings_to_json(s);
    info["epochs_done"] = state.epochs_done;
    info["train_loss"] = report.train.total;
    info["validation_loss"] = report.validation.total;
    info["validation_image_mse"] = report.validation.image;
    info["validation_joint_mse"] = report.validation.joint;
    info["train_samples"] = split.train.size();
    info["validation_samples"] = split.validation.size();
    state.trained.training = info;
    if (!s.checkpoint_path.empty()) save_checkpoint(s.checkpoint_path, state);
    result.epochs.push_back(report);
    if (callbacks.on_epoch) callbacks.on_epoch(report);
  }
  result.trained = std::move(state.trained);
  return result;
}

}  // namespace maif::nets
