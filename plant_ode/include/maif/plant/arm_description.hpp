#pragma once
// The arm as the plant, the camera and the rigid-body model see it: a serial chain of revolute joints
// read from a URDF with urdfdom. Fixed-joint descendants (flange, hand, fingers) are merged rigidly into
// the last moving link, so every moving link is one rigid body. Nothing here is Panda-specific: another
// serial arm's URDF loads the same way (`--urdf PATH`).
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace maif::plant {

// One primitive of a link's visual or collision geometry, posed in the link frame.
struct Shape {
  enum class Kind { cylinder, sphere, box };
  Kind kind = Kind::sphere;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // shape frame in link frame; cylinder axis = z
  double radius = 0.0;                                        // cylinder, sphere [m]
  double length = 0.0;                                        // cylinder full length [m]
  Eigen::Vector3d size = Eigen::Vector3d::Zero();             // box full edge lengths [m]
  double luminance = 1.0;                                     // grey level of the URDF material, 0..1
};

// A rigid body: mass properties about its centre of mass, axes parallel to the link frame.
struct LinkBody {
  std::string name;
  double mass = 0.0;                                          // [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();              // centre of mass in the link frame [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();          // about the COM [kg m^2]
  std::vector<Shape> visuals;
  std::vector<Shape> collisions;
};

struct RevoluteJoint {
  std::string name;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child link frame in parent link frame at q = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();            // unit axis in the child (= joint) frame
  double lower = 0.0, upper = 0.0;                            // position limits [rad]
  double effort = 0.0;                                        // tau_max [N m]
  double velocity = 0.0;                                      // dq_max [rad/s]
  double damping = 0.0;                                       // viscous [N m s/rad] (URDF <dynamics>)
  double friction = 0.0;                                      // Coulomb [N m] (URDF <dynamics>)
};

struct ArmDescription {
  std::string robot_name;
  std::string source_path;
  // links[0] is the fixed base (pose = world identity); links[i] (i >= 1) is moved by joints[i-1].
  std::vector<LinkBody> links;
  std::vector<RevoluteJoint> joints;
  std::string flange_link;                                    // name of the flange frame's URDF link
  Eigen::Isometry3d flange_in_last = Eigen::Isometry3d::Identity();  // flange frame in the last link's frame
  bool hand_attached = false;                                 // links below the flange merged into the last link

  int dof() const { return static_cast<int>(joints.size()); }
};

struct ArmLoadOptions {
  std::string flange_link = "link8";  // URDF link whose frame is the flange; "" = the last moving link
  bool with_hand = false;             // merge the links below the flange (hand, fingers) into the last link
};

// Parses the URDF and builds the chain. Throws std::runtime_error with a one-line reason on a missing
// or malformed file, a branching or non-revolute moving chain, non-positive masses or missing limits.
ArmDescription load_arm_urdf(const std::string& path, const ArmLoadOptions& options = {});

// The same from the URDF's XML text; `path` names it in error messages and in source_path.
ArmDescription parse_arm_urdf(const std::string& xml, const std::string& path, const ArmLoadOptions& options = {});

// The text of data/panda.urdf as it was at build time, compiled into the library: what the tools load
// when no --urdf is given, so that a copied or installed binary runs from any directory.
const char* shipped_urdf_xml();

// parse_arm_urdf(shipped_urdf_xml(), ...), named "data/panda.urdf (built in)" in errors.
ArmDescription load_shipped_arm(const ArmLoadOptions& options = {});

}  // namespace maif::plant
