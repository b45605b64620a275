// URDF -> ArmDescription with urdfdom. The parser's own diagnostics (console_bridge) are captured and
// folded into the one-line error instead of being printed.
#include "maif/plant/arm_description.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace maif::plant {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw std::runtime_error("URDF '" + path + "': " + why);
}

// Keeps the last error console_bridge reports while the parser runs.
class CapturingOutput : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN && last_.empty()) last_ = text;
  }
  std::string last_;
};

Eigen::Isometry3d to_isometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized()
                   .toRotationMatrix();
  return t;
}

double luminance_of(const urdf::Visual& v) {
  if (!v.material) return 1.0;
  const auto& c = v.material->color;
  return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;  // Rec. 709 luma
}

bool to_shape(const std::string& path, const std::string& link, const urdf::GeometrySharedPtr& g,
              const urdf::Pose& origin, double luminance, Shape& out) {
  if (!g) return false;
  out.origin = to_isometry(origin);
  out.luminance = luminance;
  switch (g->type) {
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(*g);
      out.kind = Shape::Kind::cylinder;
      out.radius = c.radius;
      out.length = c.length;
      break;
    }
    case urdf::Geometry::SPHERE:
      out.kind = Shape::Kind::sphere;
      out.radius = static_cast<const urdf::Sphere&>(*g).radius;
      break;
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*g);
      out.kind = Shape::Kind::box;
      out.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    default:
      fail(path, "link '" + link + "' uses a mesh; only cylinder, sphere and box geometry are supported");
  }
  return true;
}

LinkBody to_body(const std::string& path, const urdf::Link& link) {
  LinkBody b;
  b.name = link.name;
  if (link.inertial) {
    const auto& in = *link.inertial;
    b.mass = in.mass;
    const Eigen::Isometry3d o = to_isometry(in.origin);
    b.com = o.translation();
    Eigen::Matrix3d i;
    i << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    b.inertia = o.linear() * i * o.linear().transpose();
    if (!(b.mass >= 0.0) || !std::isfinite(b.mass)) fail(path, "link '" + link.name + "' has an invalid mass");
  }
  for (const auto& v : link.visual_array) {
    Shape s;
    if (v && to_shape(path, link.name, v->geometry, v->origin, luminance_of(*v), s)) b.visuals.push_back(s);
  }
  for (const auto& c : link.collision_array) {
    Shape s;
    if (c && to_shape(path, link.name, c->geometry, c->origin, 1.0, s)) b.collisions.push_back(s);
  }
  return b;
}

// Rigidly attaches `child` (whose frame is `child_in_parent` in the parent's frame) to `parent`.
void merge_into(LinkBody& parent, const LinkBody& child, const Eigen::Isometry3d& child_in_parent) {
  const Eigen::Matrix3d r = child_in_parent.linear();
  const Eigen::Vector3d child_com = child_in_parent * child.com;
  const double m = parent.mass + child.mass;
  if (m > 0.0) {
    const Eigen::Vector3d com = (parent.mass * parent.com + child.mass * child_com) / m;
    auto shifted = [&](double mass, const Eigen::Matrix3d& inertia, const Eigen::Vector3d& c) {
      const Eigen::Vector3d d = c - com;
      return Eigen::Matrix3d(inertia + mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
    };
    parent.inertia = shifted(parent.mass, parent.inertia, parent.com) +
                     shifted(child.mass, r * child.inertia * r.transpose(), child_com);
    parent.com = com;
    parent.mass = m;
  }
  for (Shape s : child.visuals) {
    s.origin = child_in_parent * s.origin;
    parent.visuals.push_back(s);
  }
  for (Shape s : child.collisions) {
    s.origin = child_in_parent * s.origin;
    parent.collisions.push_back(s);
  }
}

bool is_moving(const urdf::Joint& j) {
  return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS ||
         j.type == urdf::Joint::PRISMATIC || j.type == urdf::Joint::FLOATING || j.type == urdf::Joint::PLANAR;
}

// Visits the fixed-joint subtree below `link`, calling f(sublink, pose of sublink in `link`'s frame).
template <class F>
void for_each_fixed_descendant(const std::string& path, const urdf::Link& link, const Eigen::Isometry3d& pose,
                               F&& f) {
  for (const auto& j : link.child_joints)
    if (is_moving(*j)) fail(path, "joint '" + j->name + "' moves but is not on the arm's chain");
  for (const auto& c : link.child_links) {
    const auto& j = c->parent_joint;
    const Eigen::Isometry3d cp = pose * to_isometry(j->parent_to_joint_origin_transform);
    f(*c, cp);
    for_each_fixed_descendant(path, *c, cp, f);
  }
}

bool finite(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

// urdfdom parses numbers without range checks, so a description can hold NaN, Inf or negative sizes
// that the plant and camera would turn into NaN poses (fuzz_urdf found a negative sphere radius).
void validate(const std::string& path, const ArmDescription& arm) {
  auto shape_ok = [](const Shape& s) {
    if (!finite(s.origin) || !std::isfinite(s.luminance)) return false;
    switch (s.kind) {
      case Shape::Kind::cylinder: return std::isfinite(s.radius) && s.radius > 0 && std::isfinite(s.length) && s.length > 0;
      case Shape::Kind::sphere: return std::isfinite(s.radius) && s.radius > 0;
      case Shape::Kind::box: return s.size.allFinite() && (s.size.array() > 0).all();
    }
    return false;
  };
  for (const LinkBody& b : arm.links) {
    if (!b.com.allFinite() || !b.inertia.allFinite()) fail(path, "link '" + b.name + "' has a non-finite inertial");
    for (const auto* shapes : {&b.visuals, &b.collisions})
      for (const Shape& s : *shapes)
        if (!shape_ok(s)) fail(path, "link '" + b.name + "' has a shape with a non-finite or non-positive size or pose");
  }
  for (const RevoluteJoint& j : arm.joints) {
    if (!finite(j.origin) || !j.axis.allFinite()) fail(path, "joint '" + j.name + "' has a non-finite origin or axis");
    if (!std::isfinite(j.lower) || !std::isfinite(j.upper)) fail(path, "joint '" + j.name + "' has a non-finite limit");
    if (!std::isfinite(j.effort)) fail(path, "joint '" + j.name + "' has a non-finite effort limit");
    if (!(std::isfinite(j.velocity) && j.velocity >= 0)) fail(path, "joint '" + j.name + "' has an invalid velocity limit");
    if (!(std::isfinite(j.damping) && j.damping >= 0 && std::isfinite(j.friction) && j.friction >= 0))
      fail(path, "joint '" + j.name + "' has negative or non-finite damping or friction");
  }
  if (!finite(arm.flange_in_last)) fail(path, "the flange frame is not finite");
}

}  // namespace

ArmDescription load_shipped_arm(const ArmLoadOptions& options) {
  return parse_arm_urdf(shipped_urdf_xml(), "data/panda.urdf (built in)", options);
}

ArmDescription load_arm_urdf(const std::string& path, const ArmLoadOptions& options) {
  if (!std::filesystem::is_regular_file(path)) fail(path, "no such file");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) fail(path, "cannot be read");
  return parse_arm_urdf(text.str(), path, options);
}

ArmDescription parse_arm_urdf(const std::string& xml, const std::string& path, const ArmLoadOptions& options) {
  CapturingOutput capture;
  urdf::ModelInterfaceSharedPtr model;
  {
    // Restores the previous handler however the parser returns.
    struct Restore {
      ~Restore() { console_bridge::restorePreviousOutputHandler(); }
    } restore;
    console_bridge::useOutputHandler(&capture);
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {  // urdfdom's number parsing throws on some malformed values
      fail(path, std::string("not a valid URDF (") + e.what() + ")");
    }
  }
  if (!model) fail(path, "not a valid URDF" + (capture.last_.empty() ? std::string() : " (" + capture.last_ + ")"));
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) fail(path, "has no root link");

  ArmDescription arm;
  arm.robot_name = model->getName();
  arm.source_path = path;
  arm.links.push_back(to_body(path, *root));

  // Walk down the unique chain of moving joints; fixed children along the way are merged into the
  // current link (the flange subtree is handled at the end).
  urdf::LinkConstSharedPtr link = root;
  while (true) {
    urdf::JointConstSharedPtr next;
    for (const auto& j : link->child_joints) {
      if (!is_moving(*j)) continue;
      if (next) fail(path, "link '" + link->name + "' has more than one moving child joint (not a serial arm)");
      next = j;
    }
    if (!next) break;
    // Fixed children that are not on the way to the moving joint are rigid parts of this link.
    for (const auto& c : link->child_links) {
      if (c->parent_joint == next || is_moving(*c->parent_joint)) continue;
      const Eigen::Isometry3d cp = to_isometry(c->parent_joint->parent_to_joint_origin_transform);
      merge_into(arm.links.back(), to_body(path, *c), cp);
      for_each_fixed_descendant(path, *c, cp, [&](const urdf::Link& l, const Eigen::Isometry3d& p) {
        merge_into(arm.links.back(), to_body(path, l), p);
      });
    }
    if (next->type != urdf::Joint::REVOLUTE && next->type != urdf::Joint::CONTINUOUS)
      fail(path, "joint '" + next->name + "' is not revolute; only revolute serial arms are supported");
    RevoluteJoint rj;
    rj.name = next->name;
    rj.origin = to_isometry(next->parent_to_joint_origin_transform);
    rj.axis = Eigen::Vector3d(next->axis.x, next->axis.y, next->axis.z);
    if (!rj.axis.allFinite() || !(rj.axis.norm() > 0.5)) fail(path, "joint '" + next->name + "' has no axis");
    rj.axis.normalize();
    if (next->type == urdf::Joint::REVOLUTE) {
      if (!next->limits) fail(path, "joint '" + next->name + "' has no <limit>");
      rj.lower = next->limits->lower;
      rj.upper = next->limits->upper;
      rj.effort = next->limits->effort;
      rj.velocity = next->limits->velocity;
      if (!(rj.lower < rj.upper)) fail(path, "joint '" + next->name + "' has lower >= upper limit");
    } else {
      fail(path, "joint '" + next->name + "' is continuous; the plant needs position limits");
    }
    if (!(rj.effort > 0.0)) fail(path, "joint '" + next->name + "' has no positive effort limit");
    if (next->dynamics) {
      rj.damping = next->dynamics->damping;
      rj.friction = next->dynamics->friction;
    }
    arm.joints.push_back(rj);
    link = model->getLink(next->child_link_name);
    if (!link) fail(path, "joint '" + next->name + "' has no child link");
    arm.links.push_back(to_body(path, *link));
    if (!(arm.links.back().mass > 0.0)) fail(path, "moving link '" + link->name + "' has no positive mass");
  }
  if (arm.joints.empty()) fail(path, "has no revolute joints");

  // Below the last moving link: the flange frame and (optionally) the hand.
  bool flange_found = options.flange_link.empty();
  arm.flange_link = options.flange_link.empty() ? link->name : options.flange_link;
  Eigen::Isometry3d flange = Eigen::Isometry3d::Identity();
  std::vector<std::pair<const urdf::Link*, Eigen::Isometry3d>> below;
  for_each_fixed_descendant(path, *link, Eigen::Isometry3d::Identity(),
                            [&](const urdf::Link& l, const Eigen::Isometry3d& p) {
                              below.emplace_back(&l, p);
                              if (l.name == options.flange_link) {
                                flange = p;
                                flange_found = true;
                              }
                            });
  if (!flange_found) fail(path, "has no flange link '" + options.flange_link + "' below the last moving link");
  arm.flange_in_last = flange;
  if (options.with_hand) {
    for (const auto& [l, p] : below) merge_into(arm.links.back(), to_body(path, *l), p);
    arm.hand_attached = !below.empty();
  }
  validate(path, arm);
  return arm;
}

}  // namespace maif::plant
