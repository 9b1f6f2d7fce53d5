#include "sqgrasp/robot/kinematic_chain.h"

#include <tinyxml.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/format.h"
#include "sqgrasp/robot/internal/joint_axis_frame.h"

namespace sqgrasp {
namespace {

[[noreturn]] void Fail(const std::string& source, const std::string& message) {
  throw std::invalid_argument("KinematicChain::FromUrdf(): " + source + ": " + message);
}

// The <parent> or <child> link of a <joint>, as urdfdom reads it; null when
// there is none.
const char* JointLink(const TiXmlElement& joint, const char* element) {
  const TiXmlElement* link = joint.FirstChildElement(element);
  return link == nullptr ? nullptr : link->Attribute("link");
}

// urdfdom accepts joints that do not form a tree (a link that is the child of
// two joints, or a loop of joints, even a link that is its own parent), and
// then leaks the links of a loop, and the walk from the tip to the base never
// ends.
void CheckTree(const TiXmlElement& robot, const std::string& source) {
  std::map<std::string, std::pair<std::string, std::string>> parent;  // link: (joint, parent)
  for (const TiXmlElement* joint = robot.FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const char* name = joint->Attribute("name");
    const char* parent_link = JointLink(*joint, "parent");
    const char* child_link = JointLink(*joint, "child");
    if (parent_link == nullptr || child_link == nullptr) continue;  // urdfdom refuses it
    const std::string joint_name = name != nullptr ? name : "";
    const auto [it, inserted] = parent.emplace(child_link, std::make_pair(joint_name, parent_link));
    if (!inserted) {
      Fail(source, "link '" + std::string(child_link) + "' is the child of joints '" +
                       it->second.first + "' and '" + joint_name +
                       "'; a URDF is a tree: give each link at most one parent joint.");
    }
  }
  // Up from every link to a root, each link walked once (0: not yet, 1: on
  // the current walk, 2: leads to a root).
  std::map<std::string, int> state;
  for (const auto& entry : parent) {
    std::vector<const std::string*> walk;
    for (const std::string* link = &entry.first;;) {
      int& seen = state[*link];
      if (seen == 2) break;
      if (seen == 1) {
        Fail(source, "link '" + *link + "' is its own ancestor (through joint '" +
                         parent.at(*link).first +
                         "'); a URDF is a tree: fix the joints' <parent> and <child> links.");
      }
      seen = 1;
      walk.push_back(link);
      const auto up = parent.find(*link);
      if (up == parent.end()) break;
      link = &up->second.second;
    }
    for (const std::string* link : walk) state[*link] = 2;
  }
}

// urdfdom only logs why it refuses a description, so the causes users meet
// most are found first with TinyXML (which urdfdom itself parses with):
// malformed XML, revolute or prismatic joints without <limit>, and joints
// that do not form a tree.
void CheckXml(const std::string& urdf_xml, const std::string& source) {
  TiXmlDocument document;
  document.Parse(urdf_xml.c_str());
  if (document.Error()) {
    Fail(source, std::string("not well-formed XML (") + document.ErrorDesc() + " at line " +
                     std::to_string(document.ErrorRow()) + ", column " +
                     std::to_string(document.ErrorCol()) + "); fix the robot description.");
  }
  const TiXmlElement* robot = document.FirstChildElement("robot");
  if (robot == nullptr) Fail(source, "no <robot> element; is this a URDF file?");
  for (const TiXmlElement* joint = robot->FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const char* name = joint->Attribute("name");
    const char* type = joint->Attribute("type");
    if (type == nullptr || joint->FirstChildElement("limit") != nullptr) continue;
    const std::string kind = type;
    if (kind == "revolute" || kind == "prismatic") {
      Fail(source, "joint '" + std::string(name != nullptr ? name : "") + "' is " + kind +
                       " but has no <limit>; add <limit lower=\"...\" upper=\"...\" "
                       "effort=\"...\" velocity=\"...\"/> or make it continuous.");
    }
  }
  CheckTree(*robot, source);
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

std::string LinkList(const urdf::ModelInterface& model) {
  std::string list;
  int shown = 0;
  for (const auto& [name, link] : model.links_) {
    if (shown == 20) return list + ", ...";
    list += (shown++ == 0 ? "" : ", ") + name;
  }
  return list;
}

const char* TypeName(int type) {
  switch (type) {
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    default:
      return "of unknown type";
  }
}

}  // namespace

KinematicChain KinematicChain::FromUrdf(const std::string& urdf_xml, const std::string& source,
                                        const std::string& base_link, const std::string& tip_link) {
  CheckXml(urdf_xml, source);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
  if (!model) {
    Fail(source,
         "urdfdom rejected the robot description (its message on stderr gives the cause); "
         "check it against the URDF specification.");
  }
  for (const std::string& name : {base_link, tip_link}) {
    if (!model->getLink(name)) {
      Fail(source, "no link '" + name + "' in robot '" + model->getName() +
                       "'; its links are: " + LinkList(*model) + ".");
    }
  }
  if (base_link == tip_link) {
    Fail(source, "base and tip are both '" + base_link +
                     "'; a chain needs at least one moving joint between them.");
  }

  // The joints from the tip up to the base, then in chain order.
  std::vector<urdf::JointConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr link = model->getLink(tip_link); link->name != base_link;) {
    if (!link->parent_joint) {
      Fail(source, "link '" + tip_link + "' is not below link '" + base_link + "' (the root is '" +
                       link->name + "'); pick a tip in the base's subtree, or swap them.");
    }
    path.push_back(link->parent_joint);
    // CheckTree() refused loops; an always-on check that the walk ends.
    if (path.size() > model->joints_.size()) {
      Fail(source, "the joints above link '" + tip_link + "' loop; a URDF is a tree.");
    }
    link = model->getLink(link->parent_joint->parent_link_name);
  }
  std::reverse(path.begin(), path.end());

  KinematicChain chain;
  chain.link_names_.push_back(base_link);
  chain.links_.push_back(LinkFrame{});
  // X_PL: the current link in the moved frame P of the last moving joint
  // (URDF orientation; B before the first), and Q_P that joint's re-orientation.
  Eigen::Isometry3d X_PL = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d Q_P = Eigen::Matrix3d::Identity();
  for (const urdf::JointConstSharedPtr& joint : path) {
    const std::string where =
        "joint '" + joint->name + "' (on the chain " + base_link + " -> " + tip_link + ")";
    if (joint->mimic) {
      Fail(source, where + " mimics '" + joint->mimic->joint_name +
                       "'; mimic joints are not supported; pick a chain without it.");
    }
    const Eigen::Isometry3d X_LJ = ToIsometry(joint->parent_to_joint_origin_transform);
    if (!X_LJ.matrix().allFinite()) Fail(source, where + " has a non-finite <origin>.");
    const Eigen::Isometry3d X_PJ = X_PL * X_LJ;
    if (joint->type == urdf::Joint::FIXED) {
      X_PL = X_PJ;
    } else if (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::CONTINUOUS ||
               joint->type == urdf::Joint::PRISMATIC) {
      ChainJoint moving;
      moving.name = joint->name;
      moving.type = joint->type == urdf::Joint::REVOLUTE     ? JointType::kRevolute
                    : joint->type == urdf::Joint::CONTINUOUS ? JointType::kContinuous
                                                             : JointType::kPrismatic;
      moving.X_PJ = X_PJ;
      const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
      if (!axis.allFinite() || !(axis.norm() > 1e-9)) {
        Fail(source, where + " has axis (" + FormatNumber(axis.x()) + " " + FormatNumber(axis.y()) +
                         " " + FormatNumber(axis.z()) +
                         "), not a direction; give <axis xyz=\"0 0 1\"/> or "
                         "another non-zero vector.");
      }
      moving.axis_J = axis.normalized();
      if (moving.type == JointType::kContinuous) {
        moving.lower = -kPi;
        moving.upper = kPi;
      } else {
        // CheckXml() made sure <limit> is there, and urdfdom read it.
        moving.lower = joint->limits->lower;
        moving.upper = joint->limits->upper;
        if (!std::isfinite(moving.lower) || !std::isfinite(moving.upper) ||
            moving.lower > moving.upper) {
          Fail(source, where + " has lower limit " + FormatNumber(moving.lower) +
                           " and upper limit " + FormatNumber(moving.upper) +
                           "; both must be finite and lower <= upper; fix the <limit>.");
        }
      }
      const Eigen::Matrix3d Q = internal::AxisToZFrame(moving.axis_J);
      Step step;
      step.R = Q_P.transpose() * X_PJ.linear() * Q;
      step.p = Q_P.transpose() * X_PJ.translation();
      step.prismatic = moving.type == JointType::kPrismatic;
      chain.steps_.push_back(step);
      chain.joints_.push_back(moving);
      X_PL = Eigen::Isometry3d::Identity();
      Q_P = Q;
    } else {
      Fail(source, where + " is " + TypeName(joint->type) +
                       "; only revolute, continuous, prismatic and fixed joints are supported.");
    }
    LinkFrame link;
    link.joint = chain.dof() - 1;
    link.X_JL.linear() = Q_P.transpose() * X_PL.linear();
    link.X_JL.translation() = Q_P.transpose() * X_PL.translation();
    link.identity = link.X_JL.isApprox(Eigen::Isometry3d::Identity(), 0.0);
    chain.links_.push_back(link);
    chain.link_names_.push_back(joint->child_link_name);
  }
  if (chain.joints_.empty()) {
    Fail(source, "the chain " + base_link + " -> " + tip_link +
                     " has only fixed joints; pick a tip below a moving joint.");
  }

  const int n = chain.dof();
  chain.lower_.resize(n);
  chain.upper_.resize(n);
  chain.max_reach_ = X_PL.translation().norm();
  for (int i = 0; i < n; ++i) {
    const ChainJoint& joint = chain.joints_[i];
    chain.joint_names_.push_back(joint.name);
    chain.lower_[i] = joint.lower;
    chain.upper_[i] = joint.upper;
    if (i > 0) chain.max_reach_ += joint.X_PJ.translation().norm();
    if (joint.type == JointType::kPrismatic) {
      chain.max_reach_ += std::max(std::abs(joint.lower), std::abs(joint.upper));
    }
  }
  chain.X_CT_ = X_PL;
  chain.X_JT_ = chain.links_.back().X_JL;
  return chain;
}

KinematicChain KinematicChain::LoadUrdf(const std::string& path, const std::string& base_link,
                                        const std::string& tip_link) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  if (file) text << file.rdbuf();
  if (!file || file.bad()) {
    throw std::invalid_argument("KinematicChain::LoadUrdf(): cannot read '" + path +
                                "'; check the path.");
  }
  return FromUrdf(text.str(), path, base_link, tip_link);
}

int KinematicChain::LinkIndex(const std::string& link) const {
  const auto it = std::find(link_names_.begin(), link_names_.end(), link);
  return it == link_names_.end() ? -1 : static_cast<int>(it - link_names_.begin());
}

void KinematicChain::CheckSize(const Eigen::VectorXd& q, const char* function) const {
  if (q.size() != dof()) {
    throw std::invalid_argument(std::string("KinematicChain::") + function + "(): q has " +
                                std::to_string(q.size()) + " entries but the chain has " +
                                std::to_string(dof()) + " joints (" + joint_names_.front() +
                                " ... " + joint_names_.back() + ").");
  }
}

namespace {

// (R, p) ← (R, p) · X_prev_J' · Motion(q): one joint of the chain.
inline void Advance(const Eigen::Matrix3d& R_step, const Eigen::Vector3d& p_step, bool prismatic,
                    double q, Eigen::Matrix3d* R, Eigen::Vector3d* p) {
  *p += *R * p_step;
  *R = *R * R_step;
  if (prismatic) {
    *p += q * R->col(2);
  } else {
    const double c = std::cos(q), s = std::sin(q);
    const Eigen::Vector3d x = R->col(0);
    R->col(0) = c * x + s * R->col(1);
    R->col(1) = c * R->col(1) - s * x;
  }
}

inline void Store(const Eigen::Matrix3d& R, const Eigen::Vector3d& p, Eigen::Isometry3d* X) {
  X->linear() = R;
  X->translation() = p;
  X->makeAffine();
}

}  // namespace

Eigen::Isometry3d KinematicChain::TipPose(const Eigen::VectorXd& q) const {
  CheckSize(q, "TipPose");
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < dof(); ++i) {
    const Step& step = steps_[i];
    Advance(step.R, step.p, step.prismatic, q[i], &R, &p);
  }
  Eigen::Isometry3d X_BT;
  Store(R * X_JT_.linear(), p + R * X_JT_.translation(), &X_BT);
  return X_BT;
}

void KinematicChain::LinkPoses(const Eigen::VectorXd& q,
                               std::vector<Eigen::Isometry3d>* X_BL) const {
  CheckSize(q, "LinkPoses");
  if (X_BL->size() != links_.size()) X_BL->resize(links_.size());
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  int moved = -1;  // the last joint applied to (R, p)
  for (std::size_t l = 0; l < links_.size(); ++l) {
    const LinkFrame& link = links_[l];
    while (moved < link.joint) {
      ++moved;
      const Step& step = steps_[moved];
      Advance(step.R, step.p, step.prismatic, q[moved], &R, &p);
    }
    if (link.identity) {
      Store(R, p, &(*X_BL)[l]);
    } else {
      Store(R * link.X_JL.linear(), p + R * link.X_JL.translation(), &(*X_BL)[l]);
    }
  }
}

}  // namespace sqgrasp
