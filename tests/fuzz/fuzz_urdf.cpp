// libFuzzer target: URDF loading (plant_ode/src/arm_description.cpp) from the XML text. Byte 0 picks
// the load options (flange link "link8" or the last moving link; hand merged or not), the rest is the
// XML. An accepted arm must be what the plant and the rigid-body model can use: finite poses, unit
// axes, ordered finite limits, positive efforts, finite positive masses and finite inertias.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_check.hpp"
#include "maif/plant/arm_description.hpp"

using namespace maif::plant;

namespace {

bool finite(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

void check_shape(const Shape& s) {
  FUZZ_REQUIRE(finite(s.origin));
  FUZZ_REQUIRE(std::isfinite(s.radius) && s.radius >= 0);
  FUZZ_REQUIRE(std::isfinite(s.length) && s.length >= 0);
  FUZZ_REQUIRE(s.size.allFinite() && (s.size.array() >= 0).all());
  FUZZ_REQUIRE(std::isfinite(s.luminance));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  ArmLoadOptions options;
  if (data[0] & 1) options.flange_link.clear();
  options.with_hand = (data[0] & 2) != 0;
  const std::string xml(reinterpret_cast<const char*>(data) + 1, size - 1);
  ArmDescription arm;
  try {
    arm = parse_arm_urdf(xml, "fuzz.urdf", options);
  } catch (const std::runtime_error&) {
    return 0;
  }
  FUZZ_REQUIRE(arm.dof() >= 1);
  FUZZ_REQUIRE(arm.links.size() == arm.joints.size() + 1);
  FUZZ_REQUIRE(finite(arm.flange_in_last));
  for (std::size_t i = 0; i < arm.links.size(); ++i) {
    const LinkBody& b = arm.links[i];
    FUZZ_REQUIRE(std::isfinite(b.mass) && b.mass >= 0);
    if (i > 0) FUZZ_REQUIRE(b.mass > 0);
    FUZZ_REQUIRE(b.com.allFinite() && b.inertia.allFinite());
    for (const Shape& s : b.visuals) check_shape(s);
    for (const Shape& s : b.collisions) check_shape(s);
  }
  for (const RevoluteJoint& j : arm.joints) {
    FUZZ_REQUIRE(finite(j.origin));
    FUZZ_REQUIRE(j.axis.allFinite() && std::abs(j.axis.norm() - 1.0) < 1e-9);
    FUZZ_REQUIRE(std::isfinite(j.lower) && std::isfinite(j.upper) && j.lower < j.upper);
    FUZZ_REQUIRE(std::isfinite(j.effort) && j.effort > 0);
    FUZZ_REQUIRE(std::isfinite(j.velocity) && j.velocity >= 0);
    FUZZ_REQUIRE(std::isfinite(j.damping) && j.damping >= 0);
    FUZZ_REQUIRE(std::isfinite(j.friction) && j.friction >= 0);
  }
  return 0;
}
