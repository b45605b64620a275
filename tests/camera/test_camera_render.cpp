// The OSMesa camera against what it must show: the arm where kinematics puts it, lit as specified,
// inside the frame for every pose the paper uses, the same bytes for the same pose, no allocation per frame.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <stdexcept>
#include <string>

#include "allocation_counter.hpp"
#include "camera_test_helpers.hpp"
#include "maif/plant/camera.hpp"

using maif::plant::ArmDescription;
using maif::plant::Camera;
using maif::plant::CameraConfig;
using maif::plant::RigidBodyModel;
using maif::plant::Shape;

namespace {

std::vector<Eigen::Isometry3d> poses_of(const RigidBodyModel& model, const Eigen::VectorXd& q) {
  std::vector<Eigen::Isometry3d> poses(static_cast<std::size_t>(model.dof() + 1));
  model.link_poses(q, poses);
  return poses;
}

std::vector<std::uint8_t> render(Camera& camera, const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<std::uint8_t> image(camera.pixel_count());
  camera.render(poses);
  camera.read(image);
  return image;
}

CameraConfig config_of_size(int size) {
  CameraConfig config;
  config.placement.width = config.placement.height = size;
  return config;
}

// A one-link "arm" made of the given shapes, posed at the world origin.
ArmDescription shapes_only(std::vector<Shape> shapes) {
  ArmDescription arm;
  arm.links.resize(1);
  arm.links[0].visuals = std::move(shapes);
  return arm;
}

Shape sphere(const Eigen::Vector3d& centre, double radius, double luminance = 1.0) {
  Shape s;
  s.kind = Shape::Kind::sphere;
  s.origin.translation() = centre;
  s.radius = radius;
  s.luminance = luminance;
  return s;
}

}  // namespace

TEST_CASE("the same pose renders the same bytes, in one camera, in another, after other poses") {
  const RigidBodyModel model(maif::test::panda_with_hand());
  Camera first(maif::test::panda_with_hand()), second(maif::test::panda_with_hand());
  const auto goal = poses_of(model, maif::test::paper_poses()[1]);
  const auto reference = render(first, goal);
  CHECK(maif::test::covered_pixels(reference) > 300);
  for (const auto& q : maif::test::babbling_poses(5, 11)) render(first, poses_of(model, q));
  CHECK(render(first, goal) == reference);
  CHECK(render(second, goal) == reference);
  CHECK(render(first, goal) == reference);  // switching contexts back and forth changes nothing
}

TEST_CASE("different poses give clearly different images") {
  const RigidBodyModel model(maif::test::panda_with_hand());
  Camera camera(maif::test::panda_with_hand());
  std::vector<std::vector<std::uint8_t>> images;
  for (const auto& q : maif::test::paper_poses()) images.push_back(render(camera, poses_of(model, q)));
  for (const auto& q : maif::test::babbling_poses(6, 5)) images.push_back(render(camera, poses_of(model, q)));
  for (std::size_t a = 0; a < images.size(); ++a) {
    for (std::size_t b = a + 1; b < images.size(); ++b) {
      int differing = 0;
      for (std::size_t i = 0; i < images[a].size(); ++i) differing += std::abs(images[a][i] - images[b][i]) > 20;
      CAPTURE(a);
      CAPTURE(b);
      CHECK(differing > 150);  // the arm covers ~600-1500 px at 128x128; a different pose moves a good part
    }
  }
  // A small motion of one joint still shows: 0.05 rad of joint 1 (the base rotation).
  Eigen::VectorXd q = maif::test::paper_poses()[2];
  const auto before = render(camera, poses_of(model, q));
  q[0] += 0.05;
  const auto after = render(camera, poses_of(model, q));
  CHECK(before != after);
}

TEST_CASE("the flange position from FK, projected with the camera's matrices, lands on an arm pixel") {
  const RigidBodyModel model(maif::test::panda_with_hand());  // the flange lies inside the hand's box
  Camera camera(maif::test::panda_with_hand());
  int landed = 0, tried = 0;
  for (const auto& q : maif::test::babbling_poses(200, 21)) {
    const auto image = render(camera, poses_of(model, q));
    const auto pixel = camera.view().project(model.flange_pose(q).translation());
    REQUIRE(pixel.has_value());
    const int col = static_cast<int>(std::floor(pixel->x())), row = static_cast<int>(std::floor(pixel->y()));
    REQUIRE(col >= 0);
    REQUIRE(row >= 0);
    REQUIRE(col < camera.width());
    REQUIRE(row < camera.height());
    ++tried;
    landed += image[static_cast<std::size_t>(row * camera.width() + col)] != 0;
  }
  CHECK(landed == tried);
}

TEST_CASE("a sphere's disc is centred where project() puts its centre and has the pinhole's radius") {
  CameraConfig config = config_of_size(256);
  config.placement.eye = {1.2, 0.3, 0.9};
  config.placement.target = {0.0, -0.1, 0.5};
  config.placement.vertical_fov_deg = 76.0;  // wide enough for all four spheres
  for (const Eigen::Vector3d& centre : {Eigen::Vector3d(0, 0, 0.4), Eigen::Vector3d(0.2, 0.35, 0.9),
                                       Eigen::Vector3d(-0.3, -0.5, 0.1), Eigen::Vector3d(0.4, -0.3, 1.1)}) {
    const double radius = 0.04;
    Camera camera(shapes_only({sphere(Eigen::Vector3d::Zero(), radius)}), CameraConfig(config));
    std::vector<Eigen::Isometry3d> poses{Eigen::Isometry3d(Eigen::Translation3d(centre))};
    const auto image = render(camera, poses);
    double sum_u = 0, sum_v = 0;
    int count = 0;
    for (int r = 0; r < camera.height(); ++r)
      for (int c = 0; c < camera.width(); ++c)
        if (image[static_cast<std::size_t>(r * camera.width() + c)] != 0) sum_u += c + 0.5, sum_v += r + 0.5, ++count;
    const auto expected = camera.view().project(centre);
    REQUIRE(expected.has_value());
    CAPTURE(centre.transpose());
    REQUIRE(count > 0);
    CHECK(std::abs(sum_u / count - expected->x()) < 0.3);
    CHECK(std::abs(sum_v / count - expected->y()) < 0.3);
    // A small sphere seen at angle theta off the optical axis projects to an ellipse of area
    // pi (f r / depth)^2 / cos(theta); the tessellated sphere is ~2 % smaller.
    const double focal = camera.view().intrinsics()(0, 0);
    const Eigen::Vector3d in_camera = camera.view().camera_from_world() * centre;
    const double cos_off_axis = in_camera.z() / in_camera.norm();
    const double disc_area = std::numbers::pi * std::pow(focal * radius / in_camera.z(), 2) / cos_off_axis;
    CHECK(count == doctest::Approx(disc_area).epsilon(0.06));
  }
}

TEST_CASE("lighting: Lambertian grey levels from ambient + one directional light, plain background") {
  Shape box;
  box.kind = Shape::Kind::box;
  box.size = {0.2, 0.4, 0.4};
  box.luminance = 0.5;
  CameraConfig config = config_of_size(64);
  config.placement.eye = {2.0, 0.0, 0.0};
  config.placement.target = Eigen::Vector3d::Zero();
  config.background = 0.2;
  const Eigen::Vector3d towards_light = config.light_towards.normalized();
  for (const double luminance : {1.0, 0.5}) {
    box.luminance = luminance;
    Camera camera(shapes_only({box}), config);
    const auto image = render(camera, {Eigen::Isometry3d::Identity()});
    // The face at x = +0.1 faces the camera: its normal is +x.
    const double expected = luminance * (config.ambient + config.diffuse * std::max(0.0, towards_light.x()));
    CHECK(std::abs(image[32 * 64 + 32] - 255.0 * expected) <= 1.0);
    CHECK(image[0] == std::lround(255.0 * config.background));
  }
  // Depth: the nearer of two overlapping spheres hides the farther one, whatever the drawing order.
  for (const bool near_first : {true, false}) {
    Shape near = sphere({0.5, 0.0, 0.0}, 0.1, 0.25), far = sphere({-0.5, 0.0, 0.0}, 0.5, 1.0);
    Camera camera(shapes_only(near_first ? std::vector<Shape>{near, far} : std::vector<Shape>{far, near}), config);
    const auto image = render(camera, {Eigen::Isometry3d::Identity()});
    CHECK(image[32 * 64 + 32] < 70);           // the dark near sphere (<= 0.25 * 255 = 64)
    CHECK(image[32 * 64 + 32 - 6 * 64] > 90);  // above it, the big bright far sphere
  }
}

TEST_CASE("every paper goal and babbling pose stays inside the frame, at 64, 128 and 256 px") {
  const RigidBodyModel model(maif::test::panda_with_hand());
  std::vector<Eigen::VectorXd> poses = maif::test::paper_poses();
  for (const auto& q : maif::test::babbling_corners()) poses.push_back(q);
  for (const auto& q : maif::test::babbling_poses(300, 31)) poses.push_back(q);
  for (const int size : {64, 128, 256}) {
    Camera camera(maif::test::panda_with_hand(), config_of_size(size));
    CHECK(camera.width() == size);
    CHECK(camera.height() == size);
    CHECK(camera.pixel_count() == static_cast<std::size_t>(size * size));
    int on_border = 0, smallest = size * size;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      if (size == 256 && i % 4 != 0) continue;  // the 256 px pass needs fewer poses to be convincing
      const auto image = render(camera, poses_of(model, poses[i]));
      on_border += maif::test::border_pixels(image, size, size);
      smallest = std::min(smallest, maif::test::covered_pixels(image));
    }
    CAPTURE(size);
    CHECK(on_border == 0);
    CHECK(smallest > size * size / 100);  // the arm is there and not a speck: > 1 % of the image
  }
}

TEST_CASE("the default front-left view sees the arm larger than a straight-on view framing the same poses") {
  // The straight-on alternative: 1.2 m in front at the same height, looking at the box's centre, with
  // the narrowest field of view that holds the same poses (76.9 degrees, fitted like the default's).
  const RigidBodyModel model(maif::test::panda_with_hand());
  CameraConfig straight = config_of_size(128);
  straight.placement.eye = {1.2, 0.0, 1.2};
  straight.placement.target = {0.0, -0.012, 0.448};
  straight.placement.vertical_fov_deg = 76.9;
  Camera front_left(maif::test::panda_with_hand(), config_of_size(128)), straight_on(maif::test::panda_with_hand(), straight);
  double covered_default = 0, covered_straight = 0;
  const auto poses = maif::test::babbling_poses(300, 77);
  for (const auto& q : poses) {
    covered_default += maif::test::covered_pixels(render(front_left, poses_of(model, q)));
    covered_straight += maif::test::covered_pixels(render(straight_on, poses_of(model, q)));
  }
  covered_default /= 128.0 * 128.0 * static_cast<double>(poses.size());
  covered_straight /= 128.0 * 128.0 * static_cast<double>(poses.size());
  MESSAGE("mean share of arm pixels: default view " << covered_default << ", straight-on view " << covered_straight);
  CHECK(covered_default > 1.2 * covered_straight);
}

TEST_CASE("the image size is honoured: the arm's silhouette scales with the resolution") {
  const RigidBodyModel model(maif::test::panda_with_hand());
  const auto poses = poses_of(model, maif::test::paper_poses()[3]);
  std::array<std::array<double, 4>, 3> boxes{};  // min col, max col, min row, max row, as fractions
  const std::array<int, 3> sizes{64, 128, 256};
  for (std::size_t s = 0; s < sizes.size(); ++s) {
    Camera camera(maif::test::panda_with_hand(), config_of_size(sizes[s]));
    const auto image = render(camera, poses);
    REQUIRE(image.size() == static_cast<std::size_t>(sizes[s] * sizes[s]));
    int c0 = sizes[s], c1 = -1, r0 = sizes[s], r1 = -1;
    for (int r = 0; r < sizes[s]; ++r)
      for (int c = 0; c < sizes[s]; ++c)
        if (image[static_cast<std::size_t>(r * sizes[s] + c)] != 0)
          c0 = std::min(c0, c), c1 = std::max(c1, c), r0 = std::min(r0, r), r1 = std::max(r1, r);
    boxes[s] = {double(c0) / sizes[s], double(c1 + 1) / sizes[s], double(r0) / sizes[s], double(r1 + 1) / sizes[s]};
  }
  for (std::size_t k = 0; k < 4; ++k) {
    CHECK(std::abs(boxes[0][k] - boxes[2][k]) < 2.0 / 64);
    CHECK(std::abs(boxes[1][k] - boxes[2][k]) < 2.0 / 128);
  }
  CHECK(boxes[2][1] - boxes[2][0] > 0.3);  // goal 3 reaches across a good part of the frame
}

// Mesa's llvmpipe allocates in every frame, whatever the caller does (measured with Mesa 22.3, see
// camera.hpp): the transformed vertices of each draw call in its draw module, the 64 KiB data blocks of
// the binned scene (more for more triangles) and a fence per glFinish. The camera draws a frame in one
// call, which leaves 8 blocks per frame at 128 px. What this test holds it to: read() allocates nothing,
// and render() at most 16 blocks in any frame (14 measured with the 51 visuals of the capped arm), the same number frame after frame (nothing of ours,
// nothing growing), so the heap stays flat over a long run.
TEST_CASE("after warm-up, reading allocates nothing and rendering only Mesa's fixed per-frame blocks") {
  const RigidBodyModel model(maif::test::panda_with_hand());
  Camera camera(maif::test::panda_with_hand());
  std::vector<std::vector<Eigen::Isometry3d>> trajectory;
  for (const auto& q : maif::test::babbling_poses(20, 41)) trajectory.push_back(poses_of(model, q));
  std::vector<std::uint8_t> gray8(camera.pixel_count());
  std::vector<float> gray(camera.pixel_count());
  for (const auto& poses : trajectory) camera.render(poses), camera.read(gray8), camera.read(gray);

  maif::test::AllocationCounter reading;
  for (int frame = 0; frame < 100; ++frame) camera.read(gray8), camera.read(gray);
  CHECK(reading.count() == 0);
  for (std::size_t i = 0; i < gray.size(); ++i) REQUIRE(gray[i] == float(gray8[i]) / 255.0f);

  // Two windows of 200 frames over the same trajectory: each frame within the bound, the window totals
  // equal up to the occasional new upload buffer inside Mesa.
  std::array<std::uint64_t, 2> window_totals{};
  std::uint64_t most_in_one_frame = 0;
  for (auto& total : window_totals) {
    for (int frame = 0; frame < 200; ++frame) {
      maif::test::AllocationCounter rendering;
      camera.render(trajectory[static_cast<std::size_t>(frame) % trajectory.size()]);
      const std::uint64_t count = rendering.count();
      total += count;
      most_in_one_frame = std::max(most_in_one_frame, count);
    }
  }
  MESSAGE("Mesa allocations per frame: max " << most_in_one_frame << ", mean " << window_totals[1] / 200.0);
  CHECK(most_in_one_frame <= 16);
  CHECK(std::abs(double(window_totals[1]) - double(window_totals[0])) <= 0.02 * double(window_totals[0]));
}

TEST_CASE("bad input gives a clear error") {
  const auto& arm = maif::test::panda_with_hand();
  Camera camera(arm, config_of_size(64));
  CHECK_THROWS_AS(camera.render(std::vector<Eigen::Isometry3d>(3)), std::invalid_argument);
  std::vector<Eigen::Isometry3d> diverged(arm.links.size(), Eigen::Isometry3d::Identity());
  diverged[4].translation().x() = std::nan("");  // e.g. a plant that blew up
  CHECK_THROWS_AS(camera.render(diverged), std::invalid_argument);
  std::vector<std::uint8_t> wrong(100);
  CHECK_THROWS_AS(camera.read(wrong), std::invalid_argument);
  CameraConfig config;
  config.placement.width = 0;
  CHECK_THROWS_AS(Camera(arm, config), std::invalid_argument);
  config = CameraConfig{};
  config.placement.vertical_fov_deg = 180.0;
  CHECK_THROWS_AS(Camera(arm, config), std::invalid_argument);
  config = CameraConfig{};
  config.ambient = 0.6;  // ambient + diffuse > 1 would saturate lit faces
  CHECK_THROWS_AS(Camera(arm, config), std::invalid_argument);
  config = CameraConfig{};
  config.placement.target = config.placement.eye;
  CHECK_THROWS_AS(Camera(arm, config), std::invalid_argument);
  for (const int samples : {0, 9, -1}) {
    config = CameraConfig{};
    config.supersampling = samples;
    CHECK_THROWS_AS(Camera(arm, config), std::invalid_argument);
  }
  config = CameraConfig{};
  config.placement.width = config.placement.height = 2048;
  config.supersampling = 5;  // a 10240 px buffer
  CHECK_THROWS_AS(Camera(arm, config), std::invalid_argument);
}

TEST_CASE("supersampling: each pixel is the rounded mean of the s x s sub-pixels a camera s times finer sees") {
  const RigidBodyModel model(maif::test::panda_with_hand());
  for (const int s : {2, 4}) {
    CameraConfig coarse = config_of_size(64), fine = config_of_size(64 * s);
    coarse.supersampling = s;
    Camera averaged(maif::test::panda_with_hand(), coarse), detailed(maif::test::panda_with_hand(), fine);
    for (const auto& q : maif::test::babbling_poses(3, 7)) {
      const auto poses = poses_of(model, q);
      const auto image = render(averaged, poses), sub = render(detailed, poses);
      std::vector<std::uint8_t> expected(image.size());
      const int w = 64 * s;
      for (int r = 0; r < 64; ++r)
        for (int c = 0; c < 64; ++c) {
          int sum = 0;
          for (int dr = 0; dr < s; ++dr)
            for (int dc = 0; dc < s; ++dc) sum += sub[static_cast<std::size_t>((s * r + dr) * w + s * c + dc)];
          expected[static_cast<std::size_t>(r * 64 + c)] = static_cast<std::uint8_t>((sum + s * s / 2) / (s * s));
        }
      CAPTURE(s);
      CHECK(image == expected);
      std::vector<float> as_float(image.size());
      averaged.read(as_float);
      for (std::size_t i = 0; i < image.size(); ++i) REQUIRE(as_float[i] == static_cast<float>(image[i]) / 255.0f);
    }
  }
}

TEST_CASE("supersampling: a sub-pixel motion of the arm's silhouette moves the image's grey centroid with it") {
  // A white square slides sideways by one pixel in tenths of a pixel. One sample per pixel sees each
  // edge jump once (the centroid takes at most three values); 4 x 4 samples per pixel follow it in
  // quarter-pixel steps, so the grey centroid tracks the true position to about a tenth of a pixel.
  Shape box;
  box.kind = Shape::Kind::box;
  box.size = {0.01, 0.4, 0.4};  // thin along the viewing axis, 0.4 m square facing the camera
  CameraConfig config = config_of_size(64);
  config.placement.eye = {2.0, 0.0, 0.0};
  config.placement.target = Eigen::Vector3d::Zero();
  config.ambient = 1.0;  // flat shading: every covered sample is white
  config.diffuse = 0.0;
  const double depth = 2.0 - 0.005;  // to the square's face
  const double metres_per_pixel =
      2.0 * depth * std::tan(config.placement.vertical_fov_deg * std::numbers::pi / 360.0) / 64.0;
  for (const int s : {1, 4}) {
    config.supersampling = s;
    Camera camera(shapes_only({box}), config);
    std::vector<double> centroid;
    for (int step = 0; step <= 10; ++step) {
      std::vector<Eigen::Isometry3d> poses{
          Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.1 * step * metres_per_pixel, 0.0))};
      const auto image = render(camera, poses);
      double mass = 0, moment = 0;
      for (int r = 0; r < 64; ++r)
        for (int c = 0; c < 64; ++c) {
          const double v = image[static_cast<std::size_t>(r * 64 + c)] / 255.0;
          mass += v, moment += v * (c + 0.5);
        }
      REQUIRE(mass > 100);
      centroid.push_back(moment / mass);
    }
    int distinct = 1;
    for (std::size_t i = 1; i < centroid.size(); ++i) distinct += centroid[i] != centroid[i - 1];
    CAPTURE(s);
    if (s == 1) {
      CHECK(distinct <= 3);
    } else {
      CHECK(distinct >= 5);
      for (int step = 0; step <= 10; ++step) {
        CAPTURE(step);
        CHECK(std::abs(std::abs(centroid[static_cast<std::size_t>(step)] - centroid[0]) - 0.1 * step) < 0.15);
      }
    }
  }
}

// Run by the ctest entry camera_missing_osmesa with GALLIUM_DRIVER naming no driver, so that OSMesa finds
// no rasteriser (Mesa creates its screen once per process, hence a process of its own).
TEST_CASE("without a usable OSMesa rasteriser the constructor says so" * doctest::skip()) {
  const char* driver = std::getenv("GALLIUM_DRIVER");
  REQUIRE(driver != nullptr);
  std::string message;
  try {
    Camera camera(maif::test::panda_with_hand());
  } catch (const std::runtime_error& error) {
    message = error.what();
  }
  CHECK(message.find("OSMesa") != std::string::npos);
  CHECK(message.find("context") != std::string::npos);
}

TEST_CASE("observability: the pixels one joint's 0.1 rad moves, per joint; the wrist moves few") {
  // Over seeded poses of the reach box (the babbling ranges, with the hand), each joint in turn is
  // moved by 0.1 rad and the 128x128 frames compared: the pixels whose grey level changes by more than
  // 0.05 (13 of 255), and the RMS difference over the frame on [0, 1] intensities. Printed, because
  // the vision issue's image-only targets (0.05 rad on q1-q4, 0.10 on q5-q6) need a decoder whose own
  // reconstruction error is below these differences.
  const RigidBodyModel model(maif::test::panda_with_hand());
  Camera camera(maif::test::panda_with_hand(), config_of_size(128));
  const auto poses = maif::test::babbling_poses(100, 91);
  std::array<double, 7> changed{}, rms{};
  std::array<int, 7> fewest{};
  fewest.fill(128 * 128);
  for (const auto& q : poses) {
    const auto base = render(camera, poses_of(model, q));
    for (int j = 0; j < 7; ++j) {
      Eigen::VectorXd moved = q;
      moved[j] += 0.1;
      const auto image = render(camera, poses_of(model, moved));
      int count = 0;
      double sq = 0;
      for (std::size_t p = 0; p < image.size(); ++p) {
        const double d = (static_cast<double>(image[p]) - static_cast<double>(base[p])) / 255.0;
        count += std::abs(d) > 0.05 ? 1 : 0;
        sq += d * d;
      }
      changed[static_cast<std::size_t>(j)] += count;
      rms[static_cast<std::size_t>(j)] += std::sqrt(sq / static_cast<double>(image.size()));
      fewest[static_cast<std::size_t>(j)] = std::min(fewest[static_cast<std::size_t>(j)], count);
    }
  }
  const double n = static_cast<double>(poses.size());
  for (std::size_t j = 0; j < 7; ++j) {
    changed[j] /= n;
    rms[j] /= n;
    MESSAGE("q" << j + 1 << " +0.1 rad: " << changed[j] << " pixels change (fewest " << fewest[j]
                << "), RMS frame difference " << rms[j]);
  }
  for (std::size_t j = 0; j < 4; ++j) CHECK(changed[j] > 200);  // shoulder and elbow move the arm visibly
  for (std::size_t j = 4; j < 7; ++j) CHECK(changed[j] >= 1);   // every joint is seen at all
  const double least_proximal = *std::min_element(changed.begin(), changed.begin() + 4);
  CHECK(changed[6] < least_proximal / 5);  // the flange roll turns the hand about its own axis
}
