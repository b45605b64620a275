#pragma once
// Where the camera stands and how it maps the world to pixels: a pinhole looking from `eye` at `target`,
// square pixels, principal point at the image centre. This is pure geometry (no GL): the renderer in
// camera.hpp builds its OpenGL matrices from exactly these intrinsics and extrinsics, so project() tells
// tests and controllers where a world point appears in the rendered image.
//
// Pixel convention: continuous coordinates (u, v), u = column growing to the right, v = row growing
// downwards; pixel (col, row) covers [col, col+1) x [row, row+1), its centre is (col + 0.5, row + 0.5),
// and row 0 is the top of the image. Camera frame (OpenCV): x right, y down, z forward.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

namespace maif::plant {

// The default view: 1.2 m in front of the base (+x, the arm's front, as in the paper), 0.9 m to its left
// (+y) and 1.2 m up, looking at the middle of the reach workspace (0.02, -0.06, 0.49). The field of view
// is the narrowest that keeps every pose of the reach box (app/reach_tasks.hpp: q1 +-1.2, q2 [-0.2, 0.6],
// q3 +-0.5, q4 [-2.3, -0.07], q5 +-0.5, q6 [0, 2.7], q7 [-0.5, 1.2]), the paper's goals and home inside the
// square frame with the Panda hand attached and a 4 % margin (fitted over the 128 corners of the box and
// 1500 seeded poses at 384 px). Why this view and not the paper's straight-on one: from straight ahead
// the frame must be 77 degrees wide and the arm covers 4.2 % of the pixels; from the front-left corner
// 59 degrees do, the arm covers 6.2-6.8 % (10-20 % more pixels change per 0.05 rad of q1..q6), and
// reaching towards or away from the camera moves the arm across the image instead of along the optical
// axis.
struct CameraPlacement {
  int width = 128;                                   // [px]
  int height = 128;                                  // [px]
  Eigen::Vector3d eye{1.2, 0.9, 1.2};                // camera centre, world [m]
  Eigen::Vector3d target{0.02, -0.06, 0.49};         // point on the optical axis, world [m]
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();     // world direction shown as "up" in the image
  double vertical_fov_deg = 59.5;                    // full vertical (= horizontal) field of view [deg]
  double near_m = 0.05;                              // depth clipping planes [m]
  double far_m = 5.0;
};

class PinholeView {
 public:
  // Throws std::invalid_argument with a one-line reason if the sizes are not positive, the field of view
  // is not in (0, 180) degrees, the clipping planes are not 0 < near < far, eye == target, `up` is
  // parallel to the viewing direction, or any entry is not finite.
  explicit PinholeView(const CameraPlacement& placement);

  const CameraPlacement& placement() const { return placement_; }
  int width() const { return placement_.width; }
  int height() const { return placement_.height; }

  // K = [fx 0 cx; 0 fy cy; 0 0 1] in pixels: (u, v, 1)^T ~ K * p_camera.
  const Eigen::Matrix3d& intrinsics() const { return intrinsics_; }
  // Extrinsics: p_camera = camera_from_world * p_world (OpenCV camera frame).
  const Eigen::Isometry3d& camera_from_world() const { return camera_from_world_; }

  // Pixel coordinates (u, v) of a world point, or nothing if it lies at or behind the near plane.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world_point) const;
  // Depth of a world point along the optical axis [m] (negative behind the camera).
  double depth(const Eigen::Vector3d& world_point) const;

  // The same mapping as OpenGL matrices (column-major, as glLoadMatrixd expects): the modelview part
  // that takes world points to GL eye coordinates (x right, y up, z backwards) and the projection.
  const Eigen::Matrix4d& gl_view() const { return gl_view_; }
  const Eigen::Matrix4d& gl_projection() const { return gl_projection_; }

 private:
  CameraPlacement placement_;
  Eigen::Matrix3d intrinsics_;
  Eigen::Isometry3d camera_from_world_;
  Eigen::Matrix4d gl_view_;
  Eigen::Matrix4d gl_projection_;
};

}  // namespace maif::plant
