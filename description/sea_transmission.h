#pragma once
// The series-elastic transmission of paper section III.
//
// Motor shaft angles theta_m are reflected through gear and tendon ratio,
//   phi = theta_m / (n_g n_t),
// and through the tendon coupling J_t (distal tendons run over proximal
// pulleys), giving the joint-side motor position
//   theta_j = phi - (J_t - I) q,
// so that the deflection of the spring in pulley i is delta_i = q_i - theta_j,i
// (= (J_t q - phi)_i). The spring law of paper eq. (2), with damping:
//   tau_el = -k_e sin(q - theta_j) - d (q_dot - theta_j_dot).
// The springs act on the links through the coupling: tau_joint = J_t^T tau_el,
// and on the motors as the load tau_el.
//
// These are the physical laws; plant and controller each call them with their
// own parameters (the controller's may be wrong: that is the model error).

#include <cmath>

#include "description/joint_vector.h"

namespace seabed {

// Spring law (eq. 2 with damping); deflection = q - theta_j.
inline double elastic_torque(double stiffness_Nm_per_rad, double damping_Nms_per_rad,
                             double deflection_rad, double deflection_rate_rad_per_s);

// Inverse of the static spring law: the deflection q - theta_j at which the
// spring transmits tau_el. Precondition: |tau_el| < stiffness (else the spring
// cannot hold it); the result is then clamped to -+pi/2.
double deflection_for_torque(double stiffness_Nm_per_rad, double tau_el_Nm);

// theta_j from motor shaft angles and joint positions. With `offset_rad`,
// the angle of each motor behind its reduction is read that much further
// (the controller's model of a start-up offset): theta_motor / reduction +
// offset - carried. Does not allocate (once *theta_j has its size).
void joint_side_motor_position(const JointVector& reduction, const JointMatrix& coupling,
                               const JointVector& theta_motor, const JointVector& q,
                               JointVector* theta_j, const JointVector* offset_rad = nullptr);

// Inverse: motor shaft angles that put the joint-side motor position at theta_j.
void motor_position_for(const JointVector& reduction, const JointMatrix& coupling,
                        const JointVector& theta_j, const JointVector& q,
                        JointVector* theta_motor);

// The spring torques that put the joint torques tau_joint on the links:
// solves J_t^T tau_el = tau_joint (J_t^T is unit upper triangular). Does not allocate.
void spring_torques_for(const JointMatrix& coupling, const JointVector& tau_joint,
                        JointVector* tau_el);

inline double elastic_torque(double stiffness_Nm_per_rad, double damping_Nms_per_rad,
                             double deflection_rad, double deflection_rate_rad_per_s) {
  return -stiffness_Nm_per_rad * std::sin(deflection_rad) -
         damping_Nms_per_rad * deflection_rate_rad_per_s;
}

}  // namespace seabed
