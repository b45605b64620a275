// urdfdom loading of data/panda.urdf, and clear errors for bad robot descriptions.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include <Eigen/Eigenvalues>

#include "scratch_dir.hpp"
#include "maif/plant/arm_description.hpp"

using namespace maif::plant;

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = maif::test::scratch_dir("maif_test_" + name) += ".urdf";
  std::ofstream(path) << text;
  return path.string();
}
std::string error_of(const std::string& path) {
  try {
    load_arm_urdf(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("the shipped Panda URDF loads as a 7-joint chain with the datasheet limits") {
  const ArmDescription arm = load_shipped_arm();
  REQUIRE(arm.dof() == 7);
  CHECK(arm.links.size() == 8);
  CHECK(arm.joints[3].lower == doctest::Approx(-3.0718));
  CHECK(arm.joints[3].upper == doctest::Approx(-0.0698));
  CHECK(arm.joints[5].upper == doctest::Approx(3.7525));
  CHECK(arm.joints[0].effort == doctest::Approx(87.0));
  CHECK(arm.joints[6].effort == doctest::Approx(12.0));
  CHECK(arm.joints[4].velocity == doctest::Approx(2.61));
  CHECK(arm.links[1].mass == doctest::Approx(4.970684));
  CHECK(arm.links[7].mass == doctest::Approx(0.735522));
  CHECK(arm.flange_in_last.translation().z() == doctest::Approx(0.107));
  for (const auto& l : arm.links) CHECK(!l.visuals.empty());
  CHECK_FALSE(arm.hand_attached);
}

TEST_CASE("the hand is merged rigidly into link7 when asked for") {
  const ArmDescription arm = load_shipped_arm({.flange_link = "link8", .with_hand = true});
  CHECK(arm.hand_attached);
  CHECK(arm.links[7].mass == doctest::Approx(0.735522 + 0.73 + 2 * 0.015));
  CHECK(arm.links[7].visuals.size() > load_shipped_arm().links[7].visuals.size());
  // The merged inertia stays a valid (symmetric positive-definite) tensor.
  const Eigen::Matrix3d& i = arm.links[7].inertia;
  CHECK((i - i.transpose()).norm() < 1e-12);
  CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(i).eigenvalues().minCoeff() > 0.0);
}

TEST_CASE("bad robot descriptions give one-line errors") {
  CHECK(error_of("/nonexistent/panda.urdf").find("no such file") != std::string::npos);
  CHECK(error_of(write_temp("garbage", "this is not xml <<<")).find("not a valid URDF") != std::string::npos);
  CHECK(error_of(write_temp("empty", "<robot name=\"r\"><link name=\"a\"/></robot>")).find("no revolute joints") !=
        std::string::npos);
  const std::string no_limit =
      "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>"
      "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>";
  CHECK(error_of(write_temp("nolimit", no_limit)).find("continuous") != std::string::npos);
  for (const std::string& e : {error_of("/nonexistent/panda.urdf"), error_of(write_temp("garbage", "<<<"))})
    CHECK(e.find('\n') == std::string::npos);
}

TEST_CASE("fuzz_urdf regressions: a kinematic loop is a one-line error, not a crash") {
  // The shipped Panda with joint1's parent changed from link0 to link5 (found by fuzz_urdf): the
  // joints form a loop and there is no root link.
  std::ifstream in(MAIF_SOURCE_DIR "/data/panda.urdf");
  std::string panda((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "<parent link=\"link0\"/>", to = "<parent link=\"link5\"/>";
  const auto at = panda.find(from);
  REQUIRE(at != std::string::npos);
  panda.replace(at, from.size(), to);
  std::string error;
  try {
    parse_arm_urdf(panda, "loop.urdf");
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  CHECK(error.rfind("URDF 'loop.urdf': ", 0) == 0);
  CHECK(error.find('\n') == std::string::npos);
}

TEST_CASE("fuzz_urdf regressions: a negative or zero shape size is a one-line error") {
  std::ifstream in(MAIF_SOURCE_DIR "/data/panda.urdf");
  const std::string panda((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto error_with = [&](const std::string& from, const std::string& to) {
    std::string text = panda;
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    try {
      parse_arm_urdf(text, "bad.urdf");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const auto first_radius = panda.find("radius=\"");
  REQUIRE(first_radius != std::string::npos);
  const std::string radius = panda.substr(first_radius, panda.find('"', first_radius + 8) + 1 - first_radius);
  for (const char* bad : {"radius=\"-.055\"", "radius=\"0\""}) {
    const std::string e = error_with(radius, bad);
    CAPTURE(bad);
    CHECK(e.find("non-positive size") != std::string::npos);
    CHECK(e.find('\n') == std::string::npos);
  }
  // urdfdom itself rejects numbers such as "inf" or "nan"; either way the error is one line.
  const std::string e = error_with("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 inf\"/>");
  CHECK(e.rfind("URDF 'bad.urdf': ", 0) == 0);
  CHECK(e.find('\n') == std::string::npos);
}

TEST_CASE("the built-in URDF is data/panda.urdf: same text, same arm") {
  std::ifstream in(MAIF_SOURCE_DIR "/data/panda.urdf");
  std::stringstream text;
  text << in.rdbuf();
  CHECK(text.str() == std::string(shipped_urdf_xml()));
  const ArmDescription built_in = load_shipped_arm(), from_file = load_arm_urdf(MAIF_SOURCE_DIR "/data/panda.urdf");
  REQUIRE(built_in.joints.size() == from_file.joints.size());
  for (std::size_t j = 0; j < built_in.joints.size(); ++j) {
    CHECK(built_in.joints[j].name == from_file.joints[j].name);
    CHECK(built_in.joints[j].upper == from_file.joints[j].upper);
  }
}
