// The camera's pinhole geometry: where world points land in the image, and that the OpenGL matrices the
// renderer loads map points to the same pixels as the intrinsics and extrinsics.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "maif/plant/camera_view.hpp"

using maif::plant::CameraPlacement;
using maif::plant::PinholeView;

TEST_CASE("the default view stands 1.2 m in front of the base and to its left, looks back at the arm, image right = +y") {
  const PinholeView view{CameraPlacement{}};
  const CameraPlacement& p = view.placement();
  CHECK(p.eye.x() == doctest::Approx(1.2));  // the paper's 1.2 m in front
  CHECK(p.eye.y() > 0.0);
  CHECK(view.depth(Eigen::Vector3d(0, 0, 0.333)) > 1.0);  // the shoulder is in front of the camera
  // The target lands on the image centre; world up is up in the image; world +y is to the right.
  const auto centre = view.project(p.target);
  REQUIRE(centre.has_value());
  CHECK(centre->x() == doctest::Approx(64.0));
  CHECK(centre->y() == doctest::Approx(64.0));
  const auto above = view.project(p.target + Eigen::Vector3d(0, 0, 0.3));
  const auto right = view.project(p.target + Eigen::Vector3d(0, 0.3, 0));
  REQUIRE(above.has_value());
  REQUIRE(right.has_value());
  CHECK(above->y() < centre->y() - 5.0);
  CHECK(right->x() > centre->x() + 5.0);
  CHECK(view.project(p.eye + (p.eye - p.target)) == std::nullopt);  // behind the camera
}

TEST_CASE("the field of view maps a ray at half the vertical angle to the top row") {
  CameraPlacement p;
  p.width = 200;
  p.height = 100;
  p.eye = Eigen::Vector3d::Zero();
  p.target = {1.0, 0.0, 0.0};
  p.vertical_fov_deg = 60.0;
  const PinholeView view(p);
  const double half = 30.0 * std::numbers::pi / 180.0;
  const auto top = view.project({1.0, 0.0, std::tan(half)});
  REQUIRE(top.has_value());
  CHECK(top->y() == doctest::Approx(0.0).epsilon(1e-12));
  CHECK(top->x() == doctest::Approx(100.0));
  // Square pixels: the same angle sideways is 50 px from the centre column, to the right for -y
  // (looking along +x with z up, the right-hand side is -y).
  const auto side = view.project({1.0, -std::tan(half), 0.0});
  REQUIRE(side.has_value());
  CHECK(side->x() == doctest::Approx(150.0));
  CHECK(view.intrinsics()(0, 0) == doctest::Approx(view.intrinsics()(1, 1)));
  CHECK(view.depth({3.0, 0.4, -0.2}) == doctest::Approx(3.0));
}

TEST_CASE("the renderer's GL matrices put every point on the pixel project() gives") {
  CameraPlacement p;
  p.width = 160;
  p.height = 96;
  p.eye = {1.1, -0.4, 0.8};
  p.target = {0.1, 0.2, 0.3};
  const PinholeView view(p);
  std::mt19937_64 engine(3);
  std::uniform_real_distribution<double> coordinate(-0.8, 0.8);
  int checked = 0;
  for (int n = 0; n < 500; ++n) {
    const Eigen::Vector3d world(coordinate(engine), coordinate(engine), coordinate(engine) + 0.5);
    const auto pixel = view.project(world);
    if (!pixel) continue;
    const Eigen::Vector4d clip = view.gl_projection() * view.gl_view() * world.homogeneous();
    const double x_window = (clip.x() / clip.w() + 1.0) * 0.5 * p.width;
    const double y_window = (clip.y() / clip.w() + 1.0) * 0.5 * p.height;  // GL rows count from the bottom
    CHECK(x_window == doctest::Approx(pixel->x()).epsilon(1e-9));
    CHECK(p.height - y_window == doctest::Approx(pixel->y()).epsilon(1e-9));
    const double z_ndc = clip.z() / clip.w();  // inside the depth range for points between near and far
    CHECK(z_ndc > -1.0);
    CHECK(z_ndc < 1.0);
    ++checked;
  }
  CHECK(checked > 400);
}

TEST_CASE("an impossible view is refused with a reason") {
  CameraPlacement p;
  p.height = -1;
  CHECK_THROWS_AS(PinholeView{p}, std::invalid_argument);
  p = CameraPlacement{};
  p.up = (p.target - p.eye) * 2.0;
  CHECK_THROWS_AS(PinholeView{p}, std::invalid_argument);
  p = CameraPlacement{};
  p.near_m = 2.0;
  p.far_m = 1.0;
  CHECK_THROWS_AS(PinholeView{p}, std::invalid_argument);
  p = CameraPlacement{};
  p.eye.x() = std::nan("");
  CHECK_THROWS_AS(PinholeView{p}, std::invalid_argument);
}
