#include "urdf_tree.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <kdl/frames.hpp>
#include <kdl/joint.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>
#include <mutex>
#include <set>
#include <sstream>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask::detail {
namespace {

// Collects urdfdom's console_bridge messages while a parse runs, so that a parse failure can
// report what urdfdom complained about instead of printing it to stderr. console_bridge's handler
// is process-wide, hence the mutex; this only runs at setup time.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty())
        text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

urdf::ModelInterfaceSharedPtr parse(const std::string& urdf, const std::string& source) {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CapturedLog captured;
  console_bridge::useOutputHandler(&captured);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(urdf);
  } catch (const std::exception& e) {
    console_bridge::restorePreviousOutputHandler();
    throw InvalidArgument(source + ": not a valid URDF: " + e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw InvalidArgument(source + ": not a valid URDF" +
                          (captured.text().empty() ? std::string() : ": " + captured.text()));
  }
  return model;
}

// Every link must hang below the root. urdfdom accepts links that form a closed loop apart from
// the root (a -> b -> a): walking their parents would never end, so they are refused here,
// named, before any walk.
void check_tree(const urdf::ModelInterface& model, const std::string& source) {
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  std::set<std::string> reached;
  std::vector<urdf::LinkConstSharedPtr> stack{model.getRoot()};
  while (!stack.empty()) {
    const urdf::LinkConstSharedPtr link = stack.back();
    stack.pop_back();
    if (!link || !reached.insert(link->name).second)
      continue;
    for (const auto& child : link->child_links)
      stack.push_back(child);
  }
  std::string problem;
  for (const auto& link : links) {
    if (reached.count(link->name) != 0 || !problem.empty())
      continue;
    // Follow the parents until a link repeats: that part is the loop.
    std::vector<std::string> walk;
    urdf::LinkConstSharedPtr at = link;
    while (at && std::find(walk.begin(), walk.end(), at->name) == walk.end() &&
           reached.count(at->name) == 0) {
      walk.push_back(at->name);
      at = at->getParent();
    }
    if (at && reached.count(at->name) == 0) {
      std::string cycle;
      const auto start = std::find(walk.begin(), walk.end(), at->name);
      for (auto it = start; it != walk.end(); ++it)
        cycle = "'" + *it + "'" + (cycle.empty() ? "" : " -> ") + cycle;
      problem = "links " + cycle + " -> '" + walk.back() +
                "' (parent -> child) form a closed kinematic loop, not connected to the root "
                "link '" +
                model.getRoot()->name + "'; hitask needs a tree (cut the loop)";
    } else {
      problem = "link '" + link->name + "' is not connected to the root link '" +
                model.getRoot()->name + "'";
    }
  }
  if (problem.empty())
    return;
  // The links of a loop own each other (child_links are shared pointers): cut their ties so
  // that the refused model is freed.
  for (const auto& link : links) {
    if (reached.count(link->name) == 0) {
      link->child_links.clear();
      link->child_joints.clear();
    }
  }
  throw InvalidArgument(source + ": " + problem);
}

std::string link_list(const urdf::ModelInterface& model) {
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  std::vector<std::string> names;
  for (const auto& link : links)
    names.push_back(link->name);
  std::sort(names.begin(), names.end());
  std::string out;
  for (const std::string& name : names)
    out += (out.empty() ? "" : ", ") + name;
  return out;
}

KDL::Frame to_kdl(const urdf::Pose& pose) {
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w),
                    KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
}

KDL::Frame to_kdl(const Pose& pose) {
  const Eigen::Matrix3d& r = pose.rotation;
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                  r(2, 1), r(2, 2)),
                    KDL::Vector(pose.position.x(), pose.position.y(), pose.position.z()));
}

std::string joint_label(const urdf::Joint& joint) {
  return "joint '" + joint.name + "' (from link '" + joint.parent_link_name + "' to link '" +
         joint.child_link_name + "')";
}

const char* type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

// Mass properties of a URDF link in the link frame; checked for physical sense.
BodyInertial body_of(const urdf::Link& link, const std::string& source) {
  BodyInertial body;
  body.name = link.name;
  if (!link.inertial)
    return body;
  const urdf::Inertial& in = *link.inertial;
  const std::string where = source + ": link '" + link.name + "': ";
  if (!std::isfinite(in.mass) || in.mass < 0.0) {
    throw InvalidArgument(where + "mass must be finite and >= 0, got " + std::to_string(in.mass));
  }
  Eigen::Matrix3d inertia;
  inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!inertia.allFinite())
    throw InvalidArgument(where + "inertia has a non-finite entry");
  const double scale = std::max(1.0, inertia.cwiseAbs().maxCoeff());
  if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly)
          .eigenvalues()
          .minCoeff() < -1e-12 * scale) {
    throw InvalidArgument(where + "inertia is not positive semi-definite");
  }
  double x = 0, y = 0, z = 0, w = 1;
  in.origin.rotation.getQuaternion(x, y, z, w);
  const Eigen::Matrix3d rotation = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  body.mass = in.mass;
  body.com = Eigen::Vector3d(in.origin.position.x, in.origin.position.y, in.origin.position.z);
  body.inertia = rotation * inertia * rotation.transpose();
  return body;
}

// The box, cylinder and sphere visuals of a link (meshes are skipped: the viewer draws a
// capsule for a link without primitives). `body` is the link's index in ChainData::bodies.
void add_visuals(const urdf::Link& link, int body, const std::string& source,
                 std::vector<VisualShape>& out) {
  for (const urdf::VisualSharedPtr& visual : link.visual_array) {
    if (!visual || !visual->geometry)
      continue;
    VisualShape shape;
    shape.body = body;
    const urdf::Geometry& g = *visual->geometry;
    if (g.type == urdf::Geometry::BOX) {
      const auto& dim = static_cast<const urdf::Box&>(g).dim;
      shape.kind = VisualShape::Kind::box;
      shape.size = Eigen::Vector3d(dim.x, dim.y, dim.z);
    } else if (g.type == urdf::Geometry::CYLINDER) {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      shape.kind = VisualShape::Kind::cylinder;
      shape.size = Eigen::Vector3d(c.radius, c.length, 0.0);
    } else if (g.type == urdf::Geometry::SPHERE) {
      shape.kind = VisualShape::Kind::sphere;
      shape.size = Eigen::Vector3d(static_cast<const urdf::Sphere&>(g).radius, 0.0, 0.0);
    } else {
      continue;
    }
    if (!shape.size.allFinite() || (shape.size.array() < 0.0).any()) {
      throw InvalidArgument(source + ": link '" + link.name +
                            "': visual geometry sizes must be finite and >= 0");
    }
    double x = 0, y = 0, z = 0, w = 1;
    visual->origin.rotation.getQuaternion(x, y, z, w);
    shape.origin.rotation = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
    shape.origin.position = Eigen::Vector3d(visual->origin.position.x, visual->origin.position.y,
                                            visual->origin.position.z);
    out.push_back(shape);
  }
}

// A moving joint whose link (with the links fixed to it) has no mass moves nothing of its own;
// where nothing after it has mass or inertia either, the simulated mass matrix is singular
// along it. Both load, with a warning: URDFs often carry massless helper links.
void warn_massless_joints(const RobotData& data, std::vector<std::string>& warnings) {
  const std::size_t count = data.segments.size();
  std::vector<std::vector<int>> children(count);
  for (std::size_t s = 0; s < count; ++s) {
    if (data.segments[s].parent >= 0)
      children[static_cast<std::size_t>(data.segments[s].parent)].push_back(static_cast<int>(s));
  }
  for (std::size_t s = 0; s < count; ++s) {
    if (data.segments[s].joint < 0)
      continue;
    // The joint's link and the links fixed to it move as one body; the rest of its subtree
    // moves with it.
    double own = 0.0;
    double outboard = 0.0;
    std::string links;
    std::vector<std::pair<int, bool>> stack{{static_cast<int>(s), true}};
    while (!stack.empty()) {
      const auto [k, rigid] = stack.back();
      stack.pop_back();
      const BodyInertial& body = data.bodies[static_cast<std::size_t>(k)];
      outboard += body.mass + body.inertia.trace();
      if (rigid) {
        own += body.mass;
        links += (links.empty() ? "link '" : ", '") + body.name + "'";
      }
      for (int child : children[static_cast<std::size_t>(k)])
        stack.push_back({child, rigid && data.segments[static_cast<std::size_t>(child)].joint < 0});
    }
    if (own > 0.0)
      continue;
    std::string message = data.source + ": joint '" +
                          data.joint_names[static_cast<std::size_t>(data.segments[s].joint)] +
                          "' moves " + links + " with zero mass (no <inertial>, or mass 0)";
    if (outboard == 0.0)
      message +=
          "; nothing after it has mass or inertia, so the simulated mass matrix is "
          "singular along it";
    warnings.push_back(message);
  }
}

void check_offset(const Pose& offset, const std::string& what) {
  if (!offset.position.allFinite() || !offset.rotation.allFinite())
    throw InvalidArgument(what + " has a non-finite entry");
  const Eigen::Matrix3d& r = offset.rotation;
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
      r.determinant() < 0.0) {
    throw InvalidArgument(what + " rotation is not a rotation matrix");
  }
}

bool is_identity(const Pose& pose) {
  return pose.position.isZero(0.0) && pose.rotation.isIdentity(0.0);
}

KDL::RigidBodyInertia to_kdl(const BodyInertial& body) {
  const Eigen::Matrix3d& I = body.inertia;
  return KDL::RigidBodyInertia(
      body.mass, KDL::Vector(body.com.x(), body.com.y(), body.com.z()),
      KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
}

}  // namespace

KDL::Chain RobotData::chain() const {
  KDL::Chain out;
  for (int s : chain_segments)
    out.addSegment(segments[static_cast<std::size_t>(s)].segment);
  return out;
}

RobotData tree_from_urdf(const std::string& urdf, const ChainOptions& options,
                         const std::string& source) {
  const urdf::ModelInterfaceSharedPtr model = parse(urdf, source);
  check_tree(*model, source);
  RobotData data;
  data.robot_name = model->getName();
  data.source = source;
  check_offset(options.tool_offset, source + ": tool offset");

  // Base and tip links.
  const std::string base = options.base_link.empty() ? model->getRoot()->name : options.base_link;
  urdf::LinkConstSharedPtr base_link = model->getLink(base);
  if (!base_link) {
    throw InvalidArgument(source + ": base link '" + base +
                          "' not found; links are: " + link_list(*model));
  }
  std::string tip = options.tip_link;
  if (tip.empty()) {
    urdf::LinkConstSharedPtr link = base_link;
    while (link->child_links.size() == 1)
      link = link->child_links.front();
    // Where the tree branches there is no single tool: tasks name their frames.
    if (link->child_links.empty() && link != base_link)
      tip = link->name;
  }
  if (!tip.empty()) {
    urdf::LinkConstSharedPtr tip_link = model->getLink(tip);
    if (!tip_link) {
      throw InvalidArgument(source + ": tip link '" + tip +
                            "' not found; links are: " + link_list(*model));
    }
    if (tip == base) {
      throw InvalidArgument(source + ": tip link '" + tip +
                            "' is the base link; the tool needs at least one joint between them");
    }
    for (urdf::LinkConstSharedPtr link = tip_link; link->name != base; link = link->getParent()) {
      if (!link->getParent()) {
        throw InvalidArgument(source + ": tip link '" + tip + "' is not below base link '" + base +
                              "' in the URDF tree");
      }
    }
  } else if (!is_identity(options.tool_offset)) {
    throw InvalidArgument(source + ": a tool offset is given but the tree branches below base '" +
                          base + "' and no tip link is named; name the tip link");
  }
  data.base_link = base;
  data.tip_link = tip;

  // Depth-first from the base, children in the order of their joints' names.
  add_visuals(*base_link, -1, source, data.visuals);
  std::vector<double> lower, upper, velocity, effort;
  std::vector<std::pair<urdf::LinkConstSharedPtr, int>> pending{{base_link, -1}};
  bool first = true;
  while (!pending.empty()) {
    const auto [link, parent] = pending.back();
    pending.pop_back();
    int index = -1;
    if (!first) {
      index = static_cast<int>(data.segments.size());
      const urdf::Joint& joint = *link->parent_joint;
      const std::string label = source + ": " + joint_label(joint);
      const KDL::Frame origin = to_kdl(joint.parent_to_joint_origin_transform);
      const KDL::Vector axis = origin.M * KDL::Vector(joint.axis.x, joint.axis.y, joint.axis.z);
      KDL::Joint kdl_joint(joint.name, KDL::Joint::Fixed);
      int joint_index = -1;
      switch (joint.type) {
        case urdf::Joint::FIXED:
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC: {
          if (joint.mimic) {
            throw InvalidArgument(label + " mimics joint '" + joint.mimic->joint_name +
                                  "'; mimic joints are not supported (make it an independent "
                                  "joint, or fixed)");
          }
          if (!(axis.Norm() > 1e-9))
            throw InvalidArgument(label + " has a zero axis");
          const bool prismatic = joint.type == urdf::Joint::PRISMATIC;
          // KDL rotates (or slides) about the axis line through `origin.p`; the segment's tip
          // frame at q = 0 is the URDF joint frame, which is the child link's frame.
          kdl_joint = KDL::Joint(joint.name, origin.p, axis,
                                 prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
          double lo = -kInfinity, hi = kInfinity, vel = kInfinity, eff = kInfinity;
          if (joint.limits) {
            if (joint.type != urdf::Joint::CONTINUOUS) {
              lo = joint.limits->lower;
              hi = joint.limits->upper;
            }
            // URDF writes 0 (or omits the attribute) where a limit is not known.
            if (joint.limits->velocity > 0.0)
              vel = joint.limits->velocity;
            if (joint.limits->effort > 0.0)
              eff = joint.limits->effort;
          }
          if (!(lo <= hi)) {
            throw InvalidArgument(label + ": lower limit " + std::to_string(lo) +
                                  " is greater than upper limit " + std::to_string(hi));
          }
          if (std::isnan(vel) || std::isnan(eff)) {
            throw InvalidArgument(label + ": velocity or effort limit is NaN");
          }
          joint_index = static_cast<int>(data.joint_names.size());
          data.joint_names.push_back(joint.name);
          data.joint_kinds.push_back(prismatic                               ? JointKind::prismatic
                                     : joint.type == urdf::Joint::CONTINUOUS ? JointKind::continuous
                                                                             : JointKind::revolute);
          lower.push_back(lo);
          upper.push_back(hi);
          velocity.push_back(vel);
          effort.push_back(eff);
          break;
        }
        default:
          throw InvalidArgument(label + " is " + type_name(joint.type) +
                                "; hitask supports revolute, continuous, prismatic and fixed "
                                "joints on a fixed-base tree");
      }
      BodyInertial body = body_of(*link, source);
      body.parent = parent;
      add_visuals(*link, index, source, data.visuals);
      data.segments.push_back(TreeSegment{
          parent, joint_index, KDL::Segment(link->name, kdl_joint, origin, to_kdl(body))});
      data.bodies.push_back(std::move(body));
    }
    first = false;
    std::vector<urdf::LinkConstSharedPtr> children(link->child_links.begin(),
                                                   link->child_links.end());
    std::sort(children.begin(), children.end(), [](const auto& a, const auto& b) {
      return a->parent_joint->name < b->parent_joint->name;
    });
    // Reversed onto the stack so that the first child is visited first.
    for (auto it = children.rbegin(); it != children.rend(); ++it)
      pending.push_back({*it, index});
  }
  if (data.joint_names.empty()) {
    throw InvalidArgument(source + ": no moving joint below base link '" + base + "'");
  }
  warn_massless_joints(data, data.warnings);

  const auto segment_of = [&](const std::string& link) {
    if (link == base)
      return -1;
    for (std::size_t s = 0; s < data.segments.size(); ++s) {
      if (data.segments[s].segment.getName() == link)
        return static_cast<int>(s);
    }
    return -2;
  };
  const int link_segments = static_cast<int>(data.segments.size());
  if (!tip.empty()) {
    for (int s = segment_of(tip); s >= 0; s = data.segments[static_cast<std::size_t>(s)].parent)
      data.chain_segments.insert(data.chain_segments.begin(), s);
    data.is_chain = static_cast<int>(data.chain_segments.size()) == link_segments;
    if (!is_identity(options.tool_offset)) {
      BodyInertial body;
      body.name = "tool";
      body.parent = data.chain_segments.back();
      data.chain_segments.push_back(static_cast<int>(data.segments.size()));
      data.segments.push_back(
          TreeSegment{body.parent, -1,
                      KDL::Segment("tool", KDL::Joint("tool", KDL::Joint::Fixed),
                                   to_kdl(options.tool_offset), to_kdl(body))});
      data.bodies.push_back(body);
      data.tool_segment = true;
    }
  }

  // Frames: the base link, every link, then the user's; names are unique and "tool" is frame 0.
  const auto add_frame = [&](NamedFrame frame, const std::string& what) {
    if (frame.name.empty())
      throw InvalidArgument(source + ": " + what + " has an empty name");
    if (frame.name == "tool" ||
        std::any_of(data.frames.begin(), data.frames.end(),
                    [&](const NamedFrame& f) { return f.name == frame.name; })) {
      throw InvalidArgument(source + ": " + what + ": the name '" + frame.name +
                            "' is taken (by the tool frame or by a link or frame of that name); "
                            "frame names must be unique");
    }
    data.frames.push_back(std::move(frame));
  };
  add_frame(NamedFrame{base, -1, Pose{}, false}, "base link '" + base + "'");
  for (int s = 0; s < link_segments; ++s) {
    const std::string& name = data.segments[static_cast<std::size_t>(s)].segment.getName();
    // A link called "tool" that carries the tool frame unchanged is the tool frame itself.
    if (name == "tool" && name == tip && is_identity(options.tool_offset))
      continue;
    add_frame(NamedFrame{name, s, Pose{}, false}, "link '" + name + "'");
  }
  for (const FrameDefinition& definition : options.frames) {
    const std::string what = "frame '" + definition.name + "'";
    const int s = segment_of(definition.link);
    if (s == -2) {
      throw InvalidArgument(source + ": " + what + ": link '" + definition.link +
                            "' is not a link at or below base '" + base +
                            "'; links are: " + link_list(*model));
    }
    check_offset(definition.offset, source + ": " + what + " offset");
    add_frame(NamedFrame{definition.name, s, definition.offset, !is_identity(definition.offset)},
              what);
  }

  const int n = static_cast<int>(data.joint_names.size());
  data.limits = JointLimits::unlimited(n);
  for (int j = 0; j < n; ++j) {
    data.limits.position_min(j) = lower[static_cast<std::size_t>(j)];
    data.limits.position_max(j) = upper[static_cast<std::size_t>(j)];
    data.limits.velocity_max(j) = velocity[static_cast<std::size_t>(j)];
    data.limits.torque_max(j) = effort[static_cast<std::size_t>(j)];
  }
  data.limits.validate(n, source + " joint limits");
  return data;
}

}  // namespace hitask::detail
