#pragma once
// The camera of the arm: renders the arm's visual geometry (the URDF's cylinders, spheres and boxes, each
// with its material's grey level) into a W x H grayscale image with Mesa's off-screen software
// rasteriser (OSMesa, llvmpipe), so the closed loop runs with no display and no GPU.
//
// * Geometry: the pose of every link comes from the caller as world poses of arm.links[0..dof], so the
//   same camera renders the rigid-body model's FK (RigidBodyModel::link_poses) or the simulated bodies
//   (Plant::link_poses). Where the camera stands and how it maps points to pixels is PinholeView
//   (camera_view.hpp); the renderer uses exactly its matrices, so view().project(p) is where p appears.
// * Shading: one directional light plus ambient, Lambertian (no specular), plain background; the grey
//   level of a surface is luminance * (ambient + diffuse * max(0, n . l)), quantised to 8 bits.
// * Sampling: CameraConfig::supersampling s renders s x s samples per pixel (a buffer s W x s H, the same
//   projection) and averages each block, rounded to the nearest grey level: an area-integrating sensor.
// * Resources: one OSMesa context per Camera, created in the constructor with everything a frame needs:
//   meshes of the unit cylinder, sphere and box (tessellated once; each visual is a scaled unit shape)
//   and the vertex arrays. A frame poses the meshes on the CPU and draws them in one glDrawArrays call.
// * Allocation: this code allocates nothing per frame (read() nothing at all). Mesa's llvmpipe does, and
//   no GL usage avoids it (measured with Mesa 22.3): the transformed vertices of each draw call in its
//   draw module, the 64 KiB data blocks of each binned scene, a fence per glFinish; hence one draw call
//   per frame, which leaves 8 mallocs per frame at 128 px (32 with one draw per visual), the same number
//   every frame, so the heap stays flat. tests/camera holds it to that.
// * Threads: a Camera is used from one thread at a time; render() makes its context current on the
//   calling thread if it is not (re-binding allocates inside Mesa, so keep one camera per thread in a
//   hot loop). llvmpipe's own rasteriser threads follow Mesa's LP_NUM_THREADS variable; the Camera
//   does not change it.
// * Determinism: the same poses give the same bytes on one machine.
// Visual disturbances (noise, occlusion) are applied afterwards: visual_disturbance.hpp. Frame timing in
// the closed loop: frame_clock.hpp; the three together, as the loop uses them: camera_feed.hpp. PNG
// output: gray_png.hpp.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "maif/plant/arm_description.hpp"
#include "maif/plant/camera_view.hpp"

namespace maif::plant {

struct CameraConfig {
  CameraPlacement placement;                              // size, pose and field of view
  double background = 0.0;                                // grey level of empty pixels, 0..1
  double ambient = 0.3;                                   // ambient light, 0..1
  double diffuse = 0.7;                                   // directional light, 0..1 (ambient + diffuse <= 1)
  Eigen::Vector3d light_towards{1.0, -0.6, 1.2};          // world direction pointing at the light
  int cylinder_segments = 24;                             // tessellation of the unit shapes
  int sphere_stacks = 10;
  // Each pixel is the mean of supersampling x supersampling rasterised samples (1 = one sample at the
  // pixel centre). A real sensor integrates light over the pixel's area, so an edge crossing a pixel
  // gives an intermediate grey that moves smoothly with the pose; one sample per pixel jumps by a
  // whole pixel instead, which hides sub-pixel motion of the wrist and hand. 1..8.
  int supersampling = 1;
};

class Camera {
 public:
  // Creates the OSMesa context and the unit-shape display lists. Throws std::invalid_argument on a bad
  // configuration (see PinholeView, plus grey levels outside [0, 1], ambient + diffuse > 1, a zero light
  // direction, fewer than 3 segments) and std::runtime_error if OSMesa cannot create or bind a context.
  Camera(const ArmDescription& arm, const CameraConfig& config = {});
  ~Camera();
  Camera(const Camera&) = delete;
  Camera& operator=(const Camera&) = delete;

  int width() const;
  int height() const;
  std::size_t pixel_count() const;  // width * height
  const CameraConfig& config() const;
  const PinholeView& view() const;

  // Draws the arm posed by `link_poses` (world poses of arm.links[0..dof]). Throws std::invalid_argument
  // if the count differs from arm.links.size() or a pose is not finite (before touching the image).
  void render(const std::vector<Eigen::Isometry3d>& link_poses);

  // The last rendered frame, row 0 = top, row-major, into caller buffers of exactly pixel_count()
  // entries (std::invalid_argument otherwise): 8-bit grey levels, or the same values / 255 in [0, 1].
  void read(std::span<std::uint8_t> out) const;
  void read(std::span<float> out) const;

 private:
  void check_read_size(std::size_t size) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace maif::plant
