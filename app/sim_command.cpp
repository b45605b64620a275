// `maif sim`: closes the loop between a controller and the ODE plant and writes trace + summary.
#include <cmath>
#include <limits>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <optional>
#include <string>

#include "cli_parsing.hpp"
#include "commands.hpp"
#include "controllers.hpp"
#include "maif_controller.hpp"
#include "maif/kernel/maif_parameters.hpp"
#include "maif/plant/arm_description.hpp"
#include "maif/plant/plant.hpp"
#include "loop_faults.hpp"
#include "sim_loop.hpp"

namespace maif::app {
namespace {

struct SimFlags {
  std::string controller = "zero";
  double duration_s = 5.0;
  std::string out_dir = "out/sim";
  double gravity = 9.81;
  std::string gravity_comp = "auto";
  std::string q0 = "0,0,0,-0.0698,0,0,0";
  std::uint64_t seed = 1;
  std::string urdf;
  std::string hand = on_off_text(model_hand());  // the arm the compiled-in model was trained on
  std::string damping;
  std::string stiffness = "0";
  std::string armature = "0.1";
  std::string friction = "off";
  std::string noise_q = "0";
  std::string noise_qdot = "0";
  std::string q_bias = "0";
  double dt = 1e-3;
  int substeps = 4;
  std::string task = "hold";
  double goal_time_s = 4.0;
  std::string q_goal;
  int goals = 10;
  double rate_hz = 1000.0;
  std::string plots = "on";
  double tau_max_scale = 1.0;
  double bpc_goal_filter_s = 0.3;
  std::string camera = "auto";
  double camera_rate_hz = 10.0;
  int image_size = 128;
  int supersampling = model_camera_supersampling();
  bool save_frames = false;
  std::optional<double> soak_window_s;  // unset = off
  double visual_noise = 0.0;
  std::string occlusion = "off";
  MaifOptions maif;
  std::string mode = "normal";
  std::string fault_joint_dropout, fault_missed_periods, fault_torque_saturation, fault_payload;  // "" = off
  std::optional<double> fault_camera_freeze_s;
  double fault_frame_delay_s = 0.0;
  bool q0_given = false;  // --q0 given explicitly: it replaces the tasks' home start pose
};

std::string controller_list() {
  std::string s;
  for (const auto& c : controllers()) s += (s.empty() ? "" : ", ") + c.name + " (" + c.help + ")";
  return s;
}

// The --fault-* flags (loop_faults.hpp); one-line errors name the flag.
LoopFaults parse_faults(const SimFlags& f, bool camera_on) {
  LoopFaults faults;
  const auto start_and_count = [](const std::string& flag, const std::string& text) {
    const Eigen::VectorXd v = parse_vector(flag, text, 2);
    if (v[0] < 0 || v[1] < 1 || v[1] != std::floor(v[1]) || v[1] > 1e9)
      throw std::invalid_argument(flag + ": expected 'START_S,PERIODS' with START_S >= 0 and a whole PERIODS >= 1");
    return std::pair<double, long>{v[0], static_cast<long>(v[1])};
  };
  if (!f.fault_joint_dropout.empty()) {
    const auto [start, periods] = start_and_count("--fault-joint-dropout", f.fault_joint_dropout);
    faults.joint_dropout = JointDropout{start, periods};
  }
  if (!f.fault_missed_periods.empty()) {
    const auto [start, periods] = start_and_count("--fault-missed-periods", f.fault_missed_periods);
    faults.missed_periods = MissedPeriods{start, periods};
  }
  if (!f.fault_torque_saturation.empty()) {
    const Eigen::VectorXd v = parse_vector("--fault-torque-saturation", f.fault_torque_saturation, 3);
    faults.torque_saturation = TorqueSaturation{v[0], v[1], v[2]};
    if (const char* e = loop_faults_error(faults))
      throw std::invalid_argument(std::string("--fault-torque-saturation: ") + e);
  }
  if (!f.fault_payload.empty()) {
    const Eigen::VectorXd v = parse_vector("--fault-payload", f.fault_payload, 2);
    faults.payload = Payload{v[0], v[1]};
    if (const char* e = loop_faults_error(faults)) throw std::invalid_argument(std::string("--fault-payload: ") + e);
  }
  if (f.fault_camera_freeze_s) {
    if (!camera_on) throw std::invalid_argument("--fault-camera-freeze needs the camera in the loop");
    faults.camera_freeze_s = *f.fault_camera_freeze_s;
    if (const char* e = loop_faults_error(faults)) throw std::invalid_argument(std::string("--fault-camera-freeze: ") + e);
  }
  if (f.fault_frame_delay_s != 0.0) {
    if (!camera_on) throw std::invalid_argument("--fault-frame-delay needs the camera in the loop");
    faults.frame_delay_s = f.fault_frame_delay_s;
    if (const char* e = loop_faults_error(faults)) throw std::invalid_argument(std::string("--fault-frame-delay: ") + e);
  }
  return faults;
}

void run(const SimFlags& f) {
  const ControllerInfo* info = find_controller(f.controller);
  if (!info) throw std::invalid_argument("--controller: unknown controller '" + f.controller + "'");
  if (!std::isfinite(f.duration_s) || f.duration_s <= 0) throw std::invalid_argument("--duration must be > 0");
  if (!std::isfinite(f.gravity) || f.gravity < 0) throw std::invalid_argument("--gravity must be a finite value >= 0");
  if (!std::isfinite(f.dt) || f.dt <= 0 || f.dt > 0.1) throw std::invalid_argument("--dt must be in (0, 0.1] s");
  if (f.substeps < 1 || f.substeps > 1000) throw std::invalid_argument("--substeps must be in [1, 1000]");
  if (!std::isfinite(f.tau_max_scale) || f.tau_max_scale < 1.0 || f.tau_max_scale > 100.0)
    throw std::invalid_argument("--tau-max-scale must be in [1, 100]");
  if (!std::isfinite(f.bpc_goal_filter_s) || f.bpc_goal_filter_s < 0.0 || f.bpc_goal_filter_s > 10.0)
    throw std::invalid_argument("--bpc-goal-filter must be in [0, 10] s");

  plant::ArmLoadOptions load;
  load.with_hand = parse_on_off("--hand", f.hand);
  plant::ArmDescription arm = f.urdf.empty() ? plant::load_shipped_arm(load) : plant::load_arm_urdf(f.urdf, load);
  for (auto& j : arm.joints) j.effort *= f.tau_max_scale;
  const int n = arm.dof();

  plant::PlantConfig cfg;
  cfg.control_period_s = f.dt;
  cfg.substeps = f.substeps;
  cfg.gravity = Eigen::Vector3d(0, 0, -f.gravity);
  cfg.gravity_compensation =
      f.gravity_comp == "auto" ? info->robot_gravity_compensation : parse_on_off("--gravity-comp", f.gravity_comp);
  if (!f.damping.empty()) cfg.damping = parse_per_joint("--damping", f.damping, n, 0.0);
  cfg.stiffness = parse_per_joint("--stiffness", f.stiffness, n, 0.0);
  cfg.armature = parse_per_joint("--armature", f.armature, n, 0.0);
  cfg.sigmoid_friction = parse_on_off("--friction", f.friction);
  cfg.noise_q_var = parse_per_joint("--noise-q", f.noise_q, n, 0.0);
  cfg.noise_qdot_var = parse_per_joint("--noise-qdot", f.noise_qdot, n, 0.0);
  cfg.q_bias = parse_per_joint("--q-bias", f.q_bias, n, -std::numeric_limits<double>::infinity());
  cfg.seed = f.seed;

  if (!std::isfinite(f.goal_time_s) || f.goal_time_s <= 0) throw std::invalid_argument("--goal-time must be > 0");
  if (!std::isfinite(f.rate_hz) || f.rate_hz <= 0) throw std::invalid_argument("--rate must be > 0");
  const double divider_exact = 1.0 / (f.rate_hz * f.dt);
  const int divider = static_cast<int>(std::lround(divider_exact));
  if (divider < 1 || std::abs(divider_exact - divider) > 1e-6)
    throw std::invalid_argument("--rate: the controller rate must divide the plant rate " +
                                std::to_string(std::lround(1.0 / f.dt)) + " Hz (e.g. 1000, 500, 100)");

  SimSetup setup;
  setup.out_dir = f.out_dir;
  setup.controller_name = f.controller;
  setup.task_name = f.task;
  setup.control_divider = divider;
  setup.plots = parse_on_off("--plots", f.plots);
  if (f.task != "goal" && !f.q_goal.empty()) throw std::invalid_argument("--q-goal needs --task goal");
  if (f.task == "hold") {
    setup.episodes = {Episode{parse_vector("--q0", f.q0, n), {}, f.duration_s}};
  } else if (f.task == "sequence") {
    setup.episodes = sequence_task(f.goal_time_s);
  } else if (f.task == "goal") {
    if (f.q_goal.empty()) throw std::invalid_argument("--task goal needs --q-goal \"q1,...,q7\"");
    setup.episodes = single_goal_task(parse_vector("--q-goal", f.q_goal, n), f.goal_time_s);
  } else if (f.task == "random") {
    setup.episodes = random_task(f.goals, f.seed, f.goal_time_s);
  } else {
    throw std::invalid_argument("--task: unknown task '" + f.task + "' (expected hold, sequence, goal or random)");
  }
  for (auto& e : setup.episodes)
    if (f.task != "hold" && f.q0_given) e.q0 = parse_vector("--q0", f.q0, n);

  const bool camera_on = f.camera == "auto" ? (controller_uses_camera(f.controller) || f.save_frames)
                                            : parse_on_off("--camera", f.camera);
  if (f.save_frames && !camera_on) throw std::invalid_argument("--save-frames needs the camera (--camera on)");
  if (camera_on) {
    if (!std::isfinite(f.camera_rate_hz) || f.camera_rate_hz <= 0 || f.camera_rate_hz > 1000)
      throw std::invalid_argument("--camera-rate must be in (0, 1000] Hz");
    if (f.image_size < 16 || f.image_size > 1024) throw std::invalid_argument("--image-size must be in [16, 1024]");
    if (!std::isfinite(f.visual_noise) || f.visual_noise < 0)
      throw std::invalid_argument("--visual-noise must be a variance >= 0");
    plant::CameraFeedConfig cam;
    cam.camera.placement.width = cam.camera.placement.height = f.image_size;
    cam.camera.supersampling = f.supersampling;
    cam.rate_hz = f.camera_rate_hz;
    cam.disturbance.noise_variance = f.visual_noise;
    cam.disturbance.occluded = parse_on_off("--occlusion", f.occlusion);
    cam.disturbance.seed = f.seed;
    setup.camera = cam;
    setup.save_frames = f.save_frames;
  }

  if (f.soak_window_s) {
    if (!(std::isfinite(*f.soak_window_s) && *f.soak_window_s > 0.0))
      throw std::invalid_argument("--soak-window: must be > 0 s");
    setup.soak_window_s = *f.soak_window_s;
  }

  plant::Plant plant(arm, cfg);
  for (const auto& e : setup.episodes) {
    plant.reset(e.q0);  // validates q0 and every goal against the joint limits before any output
    for (const auto& g : e.goals) {
      for (int i = 0; i < n; ++i)
        if (g.q(i) < arm.joints[i].lower || g.q(i) > arm.joints[i].upper)
          throw std::invalid_argument("goal joint " + std::to_string(i + 1) + " = " + std::to_string(g.q(i)) +
                                      " rad is outside the joint limits of " + arm.joints[i].name);
    }
  }
  ControllerOptions options;
  options.dt_s = f.dt * divider;
  options.tau_max_scale = f.tau_max_scale;
  options.bpc_goal_time_constant_s = f.bpc_goal_filter_s;
  options.maif = f.maif;
  options.maif.joint_noise_sd = std::sqrt(cfg.noise_q_var.mean());
  auto controller = make_controller(f.controller, arm, options);
  if (f.mode != "normal" && f.mode != "imagine")
    throw std::invalid_argument("--mode: expected normal or imagine, got '" + f.mode + "'");
  setup.imagine = f.mode == "imagine";
  if (setup.imagine && !dynamic_cast<MentalSimulation*>(controller.get()))
    throw std::invalid_argument("--mode imagine needs a controller with a generative model (maif)");

  nlohmann::ordered_json config;
  config["urdf"] = arm.source_path;
  config["hand"] = load.with_hand;
  config["dt_s"] = f.dt;
  config["substeps"] = f.substeps;
  config["gravity_mps2"] = f.gravity;
  config["gravity_compensation"] = cfg.gravity_compensation;
  config["sigmoid_friction"] = cfg.sigmoid_friction;
  config["seed"] = f.seed;
  const Eigen::VectorXd& q0 = setup.episodes.front().q0;
  config["q0"] = std::vector<double>(q0.data(), q0.data() + n);
  config["rate_hz"] = f.rate_hz;
  config["goal_time_s"] = f.goal_time_s;
  config["tau_max_scale"] = f.tau_max_scale;
  config["camera"] = camera_on;
  if (camera_on) {
    config["camera_rate_hz"] = f.camera_rate_hz;
    config["image_size"] = f.image_size;
    config["supersampling"] = f.supersampling;
    config["visual_noise_variance"] = f.visual_noise;
    config["occlusion"] = setup.camera->disturbance.occluded;
  }
  if (f.controller == "bpc") config["bpc_goal_filter_s"] = f.bpc_goal_filter_s;
  if (f.controller == "maif") config["precision"] = f.maif.precision;
  if (f.controller == "maif" && f.maif.visual_slices != 1) {  // recorded only when used: older summaries stay byte-identical
    config["maif_visual_period"] = f.maif.visual_period;
    config["maif_visual_slices"] = f.maif.visual_slices;
  }
  setup.faults = parse_faults(f, camera_on);
  if (setup.faults.any()) config["faults"] = nlohmann::json::parse(loop_faults_json(setup.faults));
  setup.config_json = config.dump();

  const SimSummary s = run_simulation(plant, *controller, setup);
  std::printf("maif sim: controller %s, task %s, %d episode(s), %ld steps (%.3f s simulated) in %.3f s wall "
              "(%.1fx real time)\n",
              f.controller.c_str(), f.task.c_str(), s.episodes, s.steps, s.duration_s, s.wall_time_s,
              s.realtime_factor);
  std::printf("  goals reached (final EE error < 1 cm): %d of %d; EE RMSE %.4f m; max joint drift %.3g rad\n",
              s.goals_reached, s.goals, s.ee_rmse_m, s.max_joint_drift_rad);
  std::printf("  non-finite steps %ld, controller faults %ld; wrote %s/summary.json\n", s.nan_steps, s.faults,
              f.out_dir.c_str());
}

}  // namespace

void add_sim_command(CLI::App& app) {
  auto flags = std::make_shared<SimFlags>();
  CLI::App* sim = app.add_subcommand("sim", "Simulate the Panda in closed loop with a controller");
  sim->add_option("--controller", flags->controller, "Controller: " + controller_list())->capture_default_str();
  sim->add_option("--duration", flags->duration_s, "Simulated time [s]")->capture_default_str();
  sim->add_option("--out", flags->out_dir, "Output directory for trace.csv and summary.json")->capture_default_str();
  sim->add_option("--gravity", flags->gravity, "Gravity magnitude [m/s^2], downwards; Jupiter: 24.79")
      ->capture_default_str();
  sim->add_option("--gravity-comp", flags->gravity_comp,
                  "Robot-side gravity compensation from the nominal Earth model: on|off|auto "
                  "(auto: the controller's default)")
      ->capture_default_str();
  sim->add_option("--q0", flags->q0,
                  "Initial joint angles 'q1,...,q7' [rad]; default: the paper's home q = 0 with joint 4 at "
                  "its upper limit -0.0698")
      ->capture_default_str();
  sim->add_option("--seed", flags->seed, "Seed of every random draw (sensor noise)")->capture_default_str();
  sim->add_option("--urdf", flags->urdf, "Robot description [URDF file]; default: data/panda.urdf as built into maif");
  sim->add_option("--hand", flags->hand, "Attach the Franka hand rigidly to the flange: on|off (default: as the compiled-in model was trained)")->capture_default_str();
  sim->add_option("--damping", flags->damping,
                  "Joint viscous damping [N m s/rad], one value or one per joint; default: URDF <dynamics> (1.0)");
  sim->add_option("--stiffness", flags->stiffness,
                  "Joint spring stiffness [N m/rad] about q = 0, one value or one per joint "
                  "(the paper's compliance experiment: 0.61 -> 0.01)")
      ->capture_default_str();
  sim->add_option("--armature", flags->armature,
                  "Reflected motor inertia per joint [kg m^2], one value or one per joint (MuJoCo Menagerie: 0.1)")
      ->capture_default_str();
  sim->add_option("--friction", flags->friction, "Gaz et al. (2019) sigmoid joint friction: on|off")
      ->capture_default_str();
  sim->add_option("--noise-q", flags->noise_q, "Joint-angle sensor noise variance [rad^2], one or per joint")
      ->capture_default_str();
  sim->add_option("--noise-qdot", flags->noise_qdot, "Joint-velocity sensor noise variance [(rad/s)^2]")
      ->capture_default_str();
  sim->add_option("--q-bias", flags->q_bias,
                  "Encoder bias [rad] added to the measured joint angles, one or per joint (the camera sees the "
                  "true arm)")
      ->capture_default_str();
  sim->add_option("--dt", flags->dt, "Control period [s]")->capture_default_str();
  sim->add_option("--substeps", flags->substeps, "ODE steps per control period")->capture_default_str();
  sim->add_option("--task", flags->task,
                  "hold (stay at --q0 for --duration), sequence (the paper's five goals from home), goal "
                  "(--q-goal from home), random (--goals uniform goals in the reach box, each from home)")
      ->capture_default_str();
  sim->add_option("--goal-time", flags->goal_time_s, "Time per goal [s]")->capture_default_str();
  sim->add_option("--q-goal", flags->q_goal, "Joint goal 'q1,...,q7' [rad] for --task goal");
  sim->add_option("--goals", flags->goals, "Number of random goals for --task random (seeded by --seed)")
      ->capture_default_str();
  sim->add_option("--rate", flags->rate_hz, "Controller rate [Hz]; must divide the plant rate 1/--dt")
      ->capture_default_str();
  sim->add_option("--tau-max-scale", flags->tau_max_scale,
                  "Scale the torque limits tau_max of robot and controllers (the Jupiter experiment needs "
                  "about 2x on joint 2 to hold the arm)")
      ->capture_default_str();
  sim->add_option("--bpc-goal-filter", flags->bpc_goal_filter_s,
                  "BPC: time constant [s] of the first-order goal filter standing in for a motion generator; "
                  "0 feeds goal steps to the impedance law (it then limit-cycles under the 1000 N m/s rate limit)")
      ->capture_default_str();
  sim->add_option("--camera", flags->camera,
                  "The OSMesa camera in the loop: on|off|auto (auto: on for controllers that see images or "
                  "with --save-frames)")
      ->capture_default_str();
  sim->add_option("--camera-rate", flags->camera_rate_hz, "Camera frame rate [Hz] (the paper: 10)")->capture_default_str();
  sim->add_option("--image-size", flags->image_size, "Camera image width = height [px]")->capture_default_str();
  sim->add_option("--supersampling", flags->supersampling,
                  "Camera samples per pixel side, averaged (default: the camera the compiled-in model was trained "
                  "on; another value feeds it frames of a camera it has not seen)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  sim->add_flag("--save-frames", flags->save_frames, "Write every frame of the first episode to DIR/frames/ (PNG)");
  sim->add_option("--soak-window", flags->soak_window_s,
                  "Soak monitor: per window of this many simulated seconds, the controller call's CPU and wall "
                  "time, max |z|, max |tau|, non-finite steps and resident memory, to DIR/soak.csv");
  sim->add_option("--visual-noise", flags->visual_noise,
                  "Variance of additive Gaussian pixel noise on grey levels in [0, 1] (the paper: 0.25); "
                  "noisy pixels are clipped to [0, 1] as a camera's would be")
      ->capture_default_str();
  sim->add_option("--occlusion", flags->occlusion, "Camera occluded (the image is all zeros): on|off")
      ->capture_default_str();
  sim->add_option("--mode", flags->mode,
                  "normal, or imagine: the paper's mental simulation (MAIF's belief driven by the goal terms "
                  "alone, no robot); writes the imagined joint and goal-image errors")
      ->capture_default_str();
  sim->add_option("--fault-joint-dropout", flags->fault_joint_dropout,
                  "Fault: stale joint sensors 'START_S,PERIODS' (the reading at START_S for PERIODS plant periods)");
  sim->add_option("--fault-missed-periods", flags->fault_missed_periods,
                  "Fault: the controller is not called for 'START_S,PERIODS' plant periods (the last torque is held)");
  sim->add_option("--fault-camera-freeze", flags->fault_camera_freeze_s,
                  "Fault: no new camera frame from this time [s] on (the controller keeps the last)");
  sim->add_option("--fault-frame-delay", flags->fault_frame_delay_s,
                  "Fault: each frame reaches the controller this long [s, <= 1] after its capture")
      ->capture_default_str();
  sim->add_option("--fault-torque-saturation", flags->fault_torque_saturation,
                  "Fault: 'START_S,DURATION_S,SCALE': the motors get at most SCALE x tau_max for DURATION_S");
  sim->add_option("--fault-payload", flags->fault_payload,
                  "Fault: 'START_S,KG': a payload of KG welded to the flange (at the hand's TCP) at START_S, "
                  "unknown to the gravity compensation and the controller");
  // The defaults printed are the kernel's one MAIF tuning (kernel::MaifTuning).
  const kernel::MaifTuning<double> tuned;
  const auto dflt = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " (default %g)", v);
    return std::string(buf);
  };
  sim->add_option("--maif-k-q", flags->maif.k_q, "MAIF weight of the joint terms in the z update" + dflt(tuned.k_q));
  sim->add_option("--maif-k-v", flags->maif.k_v,
                  "MAIF weight of the image terms (0: proprioception only)" + dflt(tuned.k_v));
  sim->add_option("--maif-z-rate", flags->maif.z_rate, "MAIF z learning rate [1/s]" + dflt(tuned.z_rate));
  sim->add_option("--maif-k-a", flags->maif.k_a, "MAIF action gain" + dflt(tuned.k_a));
  sim->add_option("--maif-k-a-v", flags->maif.k_a_v,
                  "MAIF visual action weight: the image error also drives the torque (0: the paper's "
                  "proprioceptive action law)" + dflt(tuned.k_a_v));
  sim->add_option("--maif-var-q", flags->maif.var_q, "MAIF Sigma_q [rad^2], all joints" + dflt(tuned.var_q));
  sim->add_option("--maif-var-qdot", flags->maif.var_qdot,
                  "MAIF Sigma_qdot [(rad/s)^2], all joints" + dflt(tuned.var_qdot));
  sim->add_option("--maif-var-mu", flags->maif.var_mu, "MAIF Sigma_mu, all joints" + dflt(tuned.var_mu));
  sim->add_option("--maif-var-muprime", flags->maif.var_muprime,
                  "MAIF Sigma_mu', all joints" + dflt(tuned.var_muprime));
  sim->add_option("--maif-k-mu", flags->maif.k_mu, "MAIF belief gain k_mu" + dflt(tuned.k_mu));
  sim->add_option("--maif-visual-period", flags->maif.visual_period,
                  "MAIF: run the image terms every N controller steps")
      ->capture_default_str();
  sim->add_option("--maif-visual-slices", flags->maif.visual_slices,
                  "MAIF: spread one frame's visual work (decoder forward, pixel errors, VJP) over N controller "
                  "steps, its image term applied once on the N-th (1: all on the visual step; N <= "
                  "--maif-visual-period)")
      ->capture_default_str();
  sim->add_option("--maif-warm-up", flags->maif.warm_up, "MAIF start-up iterations without action (the paper: 300)")
      ->capture_default_str();
  sim->add_option("--precision", flags->maif.precision,
                  "MAIF arithmetic: float, q16 (the step in integers: int16 decoders, Q15.16 law) or q8 "
                  "(int8 decoders, the same law)")
      ->check(CLI::IsMember({"float", "q16", "q8"}))
      ->capture_default_str();
  sim->add_option("--plots", flags->plots, "Write the figures (PNG + SVG, gnuplot): on|off")->capture_default_str();
  sim->callback([flags, sim] {
    flags->q0_given = sim->count("--q0") > 0;
    run(*flags);
  });
}

}  // namespace maif::app
