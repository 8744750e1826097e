#include "control/robot_model.h"

#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>

#include "description/check.h"

namespace seabed {
namespace {

KDL::Vector to_kdl(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

KDL::Frame to_kdl(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d r = pose.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                  r(2, 1), r(2, 2)),
                    to_kdl(pose.translation()));
}

Eigen::Isometry3d to_eigen(const KDL::Frame& frame) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.linear()(r, c) = frame.M(r, c);
    pose.translation()(r) = frame.p(r);
  }
  return pose;
}

KDL::Chain build_chain(const RobotDescription& description) {
  KDL::Chain chain;
  for (int i = 0; i < description.dof(); ++i) {
    const JointDescription& joint = description.joints[i];
    const LinkDescription& link = description.links[i];
    const KDL::Frame origin = to_kdl(joint.origin);
    // KDL wants the axis in the segment's root (parent) frame; the description
    // has it in the child frame, which at q = 0 is the origin's rotation away.
    const KDL::Joint kdl_joint(joint.name, origin.p, origin.M * to_kdl(joint.axis),
                               KDL::Joint::RotAxis);
    const Eigen::Matrix3d& i_c = link.inertia_kgm2;
    const KDL::RigidBodyInertia inertia(
        link.mass_kg, to_kdl(link.com_m),
        KDL::RotationalInertia(i_c(0, 0), i_c(1, 1), i_c(2, 2), i_c(0, 1), i_c(0, 2), i_c(1, 2)));
    // The segment's tip is the child link frame; its inertia is expressed there.
    chain.addSegment(KDL::Segment(link.name, kdl_joint, origin, inertia));
  }
  chain.addSegment(KDL::Segment(description.tool_frame, KDL::Joint(KDL::Joint::Fixed),
                                to_kdl(description.tool_in_last_link)));
  return chain;
}

}  // namespace

struct RobotModel::Kdl {
  Kdl(KDL::Chain kdl_chain, const Eigen::Vector3d& gravity, unsigned int n)
      : chain(std::move(kdl_chain)),
        dynamics(chain, to_kdl(gravity)),
        inverse_dynamics(chain, to_kdl(gravity)),
        jacobian_solver(chain),
        fk_solver(chain),
        q(n),
        q_dot(n),
        zero(n),
        no_wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero()),
        torque(n),
        mass(n),
        mass_minus(n),
        jacobian(n),
        frames(chain.getNrOfSegments()) {
    zero.data.setZero();
  }

  // Declared first: the solvers below keep a reference to it.
  KDL::Chain chain;
  KDL::ChainDynParam dynamics;
  KDL::ChainIdSolver_RNE inverse_dynamics;
  KDL::ChainJntToJacSolver jacobian_solver;
  KDL::ChainFkSolverPos_recursive fk_solver;
  KDL::JntArray q;
  KDL::JntArray q_dot;
  KDL::JntArray zero;  // joint accelerations of bias_torque
  KDL::Wrenches no_wrenches;
  KDL::JntArray torque;
  KDL::JntSpaceInertiaMatrix mass;
  KDL::JntSpaceInertiaMatrix mass_minus;
  KDL::Jacobian jacobian;
  KDL::Frame frame;
  std::vector<KDL::Frame> frames;  // each segment's tip in the base frame
};

RobotModel::RobotModel(const RobotDescription& description, const RobotModelParams& params)
    : dof_(description.dof()), params_(params) {
  SEABED_CHECK(dof_ >= 1 && dof_ <= kMaxDof);
  SEABED_CHECK(static_cast<int>(description.links.size()) == dof_);
  kdl_ = std::make_unique<Kdl>(build_chain(description), params_.gravity_m_per_s2,
                               static_cast<unsigned int>(dof_));
  SEABED_CHECK(static_cast<int>(kdl_->chain.getNrOfJoints()) == dof_);
}

RobotModel::~RobotModel() = default;
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;

void RobotModel::gravity(const JointVector& q, JointVector* g) const {
  SEABED_CHECK(g != nullptr && q.size() == dof_);
  kdl_->q.data = q;
  const int error = kdl_->dynamics.JntToGravity(kdl_->q, kdl_->torque);
  SEABED_CHECK(error == KDL::SolverI::E_NOERROR);
  *g = kdl_->torque.data;
}

void RobotModel::mass_matrix(const JointVector& q, JointMatrix* m) const {
  SEABED_CHECK(m != nullptr && q.size() == dof_);
  kdl_->q.data = q;
  const int error = kdl_->dynamics.JntToMass(kdl_->q, kdl_->mass);
  SEABED_CHECK(error == KDL::SolverI::E_NOERROR);
  *m = kdl_->mass.data;
}

void RobotModel::coriolis(const JointVector& q, const JointVector& q_dot, JointVector* c) const {
  SEABED_CHECK(c != nullptr && q.size() == dof_ && q_dot.size() == dof_);
  kdl_->q.data = q;
  kdl_->q_dot.data = q_dot;
  const int error =
      kdl_->dynamics.JntToCoriolis(kdl_->q, kdl_->q_dot, kdl_->torque);
  SEABED_CHECK(error == KDL::SolverI::E_NOERROR);
  *c = kdl_->torque.data;
}

void RobotModel::bias_torque(const JointVector& q, const JointVector& q_dot, JointVector* n) const {
  SEABED_CHECK(n != nullptr && q.size() == dof_ && q_dot.size() == dof_);
  kdl_->q.data = q;
  kdl_->q_dot.data = q_dot;
  const int error = kdl_->inverse_dynamics.CartToJnt(
      kdl_->q, kdl_->q_dot, kdl_->zero, kdl_->no_wrenches, kdl_->torque);
  SEABED_CHECK(error == KDL::SolverI::E_NOERROR);
  *n = kdl_->torque.data;
}

void RobotModel::coriolis_transpose_times_velocity(const JointVector& q, const JointVector& q_dot,
                                                   JointVector* out) const {
  SEABED_CHECK(out != nullptr && q.size() == dof_ && q_dot.size() == dof_);
  const double speed = q_dot.norm();
  if (speed == 0.0) {
    out->setZero(dof_);  // C(q, 0) = 0
    return;
  }
  const double h = kMassDerivativeStep_rad;
  int error = 0;
  kdl_->q.data = q + (h / speed) * q_dot;
  error |= kdl_->dynamics.JntToMass(kdl_->q, kdl_->mass);
  kdl_->q.data = q - (h / speed) * q_dot;
  error |= kdl_->dynamics.JntToMass(kdl_->q, kdl_->mass_minus);
  SEABED_CHECK(error == KDL::SolverI::E_NOERROR);
  // In place, so that Eigen makes no temporary matrix: mass becomes 2 h Mdot / |q_dot|.
  kdl_->mass.data -= kdl_->mass_minus.data;
  JointVector mdot_q_dot(dof_);
  mdot_q_dot.noalias() = kdl_->mass.data * q_dot;
  mdot_q_dot *= speed / (2.0 * h);

  coriolis(q, q_dot, out);
  *out = mdot_q_dot - *out;
}

Eigen::Isometry3d RobotModel::tool_pose(const JointVector& q) const {
  SEABED_CHECK(q.size() == dof_);
  kdl_->q.data = q;
  const int error = kdl_->fk_solver.JntToCart(kdl_->q, kdl_->frame);
  SEABED_CHECK(error == KDL::SolverI::E_NOERROR);
  return to_eigen(kdl_->frame);
}

void RobotModel::tool_jacobian(const JointVector& q, ToolJacobian* jacobian) const {
  SEABED_CHECK(jacobian != nullptr && q.size() == dof_);
  kdl_->q.data = q;
  // KDL's reference point is the tip of the last segment (the tool frame), its
  // axes the base frame's, its rows linear then angular: exactly ours.
  const int error = kdl_->jacobian_solver.JntToJac(kdl_->q, kdl_->jacobian);
  SEABED_CHECK(error == KDL::SolverI::E_NOERROR);
  *jacobian = kdl_->jacobian.data;
}

void RobotModel::tool_kinematics(const JointVector& q, Eigen::Isometry3d* pose,
                                 ToolJacobian* jacobian) const {
  SEABED_CHECK(pose != nullptr && jacobian != nullptr && q.size() == dof_);
  kdl_->q.data = q;
  const int error = kdl_->fk_solver.JntToCart(kdl_->q, kdl_->frames);
  SEABED_CHECK(error == KDL::SolverI::E_NOERROR);
  // One segment per joint, then the fixed tool segment (build_chain).
  const KDL::Vector tool = kdl_->frames[dof_].p;
  jacobian->resize(6, dof_);
  for (int i = 0; i < dof_; ++i) {
    const KDL::Joint& joint = kdl_->chain.getSegment(i).getJoint();
    // The joint's axis and origin are given in its segment's root frame: the
    // previous segment's tip (the base for the first).
    const KDL::Frame root = i == 0 ? KDL::Frame::Identity() : kdl_->frames[i - 1];
    const KDL::Vector axis = root.M * joint.JointAxis();
    const KDL::Vector linear = axis * (tool - root * joint.JointOrigin());
    for (int r = 0; r < 3; ++r) {
      (*jacobian)(r, i) = linear(r);
      (*jacobian)(r + 3, i) = axis(r);
    }
  }
  *pose = to_eigen(kdl_->frames[dof_]);
}

Eigen::Isometry3d RobotModel::link_pose(const JointVector& q, int link_index) const {
  SEABED_CHECK(q.size() == dof_ && link_index >= 0 && link_index < dof_);
  kdl_->q.data = q;
  // Segment k is moved by joint k (there is no fixed segment before the tool),
  // so the tip of segment link_index is reached after link_index + 1 segments.
  const int error =
      kdl_->fk_solver.JntToCart(kdl_->q, kdl_->frame, link_index + 1);
  SEABED_CHECK(error == KDL::SolverI::E_NOERROR);
  return to_eigen(kdl_->frame);
}

void RobotModel::point_jacobian(const JointVector& q, int link_index, const Eigen::Vector3d& point_m,
                                PointJacobian* jacobian) const {
  SEABED_CHECK(jacobian != nullptr && q.size() == dof_ && link_index >= 0 && link_index < dof_);
  kdl_->q.data = q;
  // Up to the tip of segment link_index (the link frame), as in link_pose;
  // the columns of the joints beyond stay zero.
  int error = kdl_->jacobian_solver.JntToJac(kdl_->q, kdl_->jacobian, link_index + 1);
  error |= kdl_->fk_solver.JntToCart(kdl_->q, kdl_->frame, link_index + 1);
  SEABED_CHECK(error == KDL::SolverI::E_NOERROR);
  kdl_->jacobian.changeRefPoint(to_kdl(point_m) - kdl_->frame.p);
  *jacobian = kdl_->jacobian.data.topRows(3);
}

double effective_mass_kg(const JointMatrix& mass, const PointJacobian& jacobian,
                         const Eigen::Vector3d& direction) {
  SEABED_CHECK(mass.rows() == jacobian.cols() && mass.cols() == jacobian.cols());
  const JointVector jt_u = jacobian.transpose() * direction;
  const double inverse = jt_u.dot(mass.llt().solve(jt_u));
  return inverse > 0.0 ? 1.0 / inverse : std::numeric_limits<double>::infinity();
}

}  // namespace seabed
