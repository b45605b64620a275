// `maif render`: one camera frame of the arm at the given joint angles, as an 8-bit grayscale PNG.
// Registered by main.cpp through add_render_command(app).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_parsing.hpp"
#include "commands.hpp"
#include "maif_controller.hpp"
#include "maif/atomic_file.hpp"
#include "maif/plant/arm_description.hpp"
#include "maif/plant/camera.hpp"
#include "maif/plant/gray_png.hpp"
#include "maif/plant/rigid_body_model.hpp"
#include "maif/plant/visual_disturbance.hpp"

namespace maif::app {
namespace {

struct RenderFlags {
  std::string q;
  std::string out;
  int size = 128;
  int supersampling = model_camera_supersampling();
  std::string camera;
  std::string hand = on_off_text(model_hand());  // a goal image must show the arm the model learnt
  std::string urdf;
  double noise = 0.0;
  std::string occlude = "off";
  std::uint64_t seed = 1;
};

// "ex,ey,ez,tx,ty,tz,fov": eye and target in the world frame [m], full vertical field of view [deg].
void apply_camera_flag(const std::string& text, plant::CameraPlacement& placement) {
  const Eigen::VectorXd v = parse_vector("--camera", text, 7);
  placement.eye = v.head<3>();
  placement.target = v.segment<3>(3);
  placement.vertical_fov_deg = v[6];
}

std::string default_camera_text() {
  const plant::CameraPlacement p;
  char text[160];
  std::snprintf(text, sizeof text, "%g,%g,%g,%g,%g,%g,%g", p.eye.x(), p.eye.y(), p.eye.z(), p.target.x(), p.target.y(),
                p.target.z(), p.vertical_fov_deg);
  return text;
}

void run(const RenderFlags& f) {
  if (f.out.empty()) throw std::invalid_argument("--out: a PNG file name is required");
  if (f.size < 1 || f.size > 4096) throw std::invalid_argument("--size must be in [1, 4096] px");
  if (!std::isfinite(f.noise) || f.noise < 0.0) throw std::invalid_argument("--noise must be a variance >= 0");

  plant::ArmLoadOptions load;
  load.with_hand = parse_on_off("--hand", f.hand);
  const plant::ArmDescription arm = f.urdf.empty() ? plant::load_shipped_arm(load) : plant::load_arm_urdf(f.urdf, load);
  const Eigen::VectorXd q = parse_vector("--q", f.q, arm.dof());
  for (int j = 0; j < arm.dof(); ++j) {
    const plant::RevoluteJoint& joint = arm.joints[static_cast<std::size_t>(j)];
    if (q[j] < joint.lower || q[j] > joint.upper)
      throw std::invalid_argument("--q: joint " + std::to_string(j + 1) + " = " + std::to_string(q[j]) +
                                  " rad lies outside its limits [" + std::to_string(joint.lower) + ", " +
                                  std::to_string(joint.upper) + "]");
  }

  plant::CameraConfig config;
  config.placement.width = config.placement.height = f.size;
  config.supersampling = f.supersampling;
  if (!f.camera.empty()) apply_camera_flag(f.camera, config.placement);
  plant::Camera camera(arm, config);

  const plant::RigidBodyModel model(arm);
  std::vector<Eigen::Isometry3d> link_poses(arm.links.size());
  model.link_poses(q, link_poses);
  camera.render(link_poses);

  std::vector<float> image(camera.pixel_count());
  camera.read(image);
  plant::VisualDisturbanceConfig disturbance;
  disturbance.noise_variance = f.noise;
  disturbance.occluded = parse_on_off("--occlude", f.occlude);
  disturbance.seed = f.seed;
  plant::VisualDisturbance(disturbance).apply(image);
  std::vector<std::uint8_t> pixels(camera.pixel_count());
  plant::to_gray8(image, pixels);
  AtomicFile file(f.out);
  plant::write_gray_png(file.temporary().string(), camera.width(), camera.height(), pixels);
  file.commit();
  std::printf("maif render: wrote %s (%dx%d grayscale)\n", f.out.c_str(), camera.width(), camera.height());
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto flags = std::make_shared<RenderFlags>();
  CLI::App* render = app.add_subcommand("render", "Render the camera's view of the arm at given joint angles to a PNG");
  render->add_option("--q", flags->q, "Joint angles [rad], comma-separated, one per joint")->required();
  render->add_option("--out", flags->out, "Output file (8-bit grayscale PNG)")->required();
  render->add_option("--size", flags->size, "Image width = height [px]")->capture_default_str();
  render->add_option("--supersampling", flags->supersampling,
                     "Samples per pixel side, averaged (an area-integrating sensor; 1 = one sample per pixel; default: "
                     "the compiled-in model's training camera)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  render->add_option("--camera", flags->camera,
                     "Camera as 'ex,ey,ez,tx,ty,tz,fov': eye and target [m], vertical field of view [deg]; "
                     "default " + default_camera_text());
  render->add_option("--hand", flags->hand, "Draw the Franka hand on the flange: on|off (default: as the compiled-in model was trained)")->capture_default_str();
  render->add_option("--urdf", flags->urdf, "Robot description [URDF file]; default: data/panda.urdf as built into maif");
  render->add_option("--noise", flags->noise, "Variance of additive Gaussian pixel noise (paper: 0.25)")
      ->capture_default_str();
  render->add_option("--occlude", flags->occlude, "Occluded camera, image = zeros: on|off")->capture_default_str();
  render->add_option("--seed", flags->seed, "Seed of the pixel noise")->capture_default_str();
  render->callback([flags] { run(*flags); });
}

}  // namespace maif::app
