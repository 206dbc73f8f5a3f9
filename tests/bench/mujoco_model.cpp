#include "mujoco_model.hpp"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "boogie/common/kinematics.hpp"
#include "boogie/common/robot.hpp"

namespace boogie::bench {

namespace {

using kinematics::Vec3;

Vec3<double> minus(const Vec3<double>& a, const Vec3<double>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }

/// Writes "x y z" with 9 significant digits.
std::ostream& operator<<(std::ostream& o, const Vec3<double>& v) { return o << v.x << ' ' << v.y << ' ' << v.z; }

}  // namespace

std::string mujoco_model_xml(const plant::PlantConfig& config) {
  const double r = robot::kTrunkOuterRadius_m;
  const double h = robot::kTrunkHeight_m;
  const double trunk_mass = config.mass_scale * robot::kAluminiumDensity_kg_m3 * 1.5 * std::sqrt(3.0) * r * r * h;
  const double ixx = trunk_mass * (5.0 / 24.0 * r * r + h * h / 12.0);
  const double izz = trunk_mass * 5.0 / 12.0 * r * r;
  const double density = config.mass_scale * robot::kAluminiumDensity_kg_m3;
  std::ostringstream x;
  x.precision(9);
  x << "<mujoco model=\"boogie\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"auto\"/>\n"
    << "  <option timestep=\"" << config.step_s << "\" gravity=\"0 0 " << -config.gravity_mps2 << "\"/>\n"
    // Only the robot and the ground collide (contype 2 against conaffinity 2), as in the ODE plant.
    // Contacts as stiff as the plant's spring-damper (solref's direct form: −stiffness −damping),
    // at full impedance (MuJoCo's default would let the feet sink millimetres).
    << "  <default><geom contype=\"2\" conaffinity=\"1\" friction=\"" << config.contact.friction << " 0.005 0.0001\" solref=\""
    << -config.contact.stiffness_N_per_m << ' ' << -config.contact.damping_Ns_per_m << "\" solimp=\"0.99 0.99 0.001\"/>\n"
    << "    <joint armature=\"" << config.servo.reflected_inertia_kgm2 << "\" damping=\"" << config.servo.viscous_friction_Nms_per_rad
    << "\" limited=\"true\"/></default>\n"
    << "  <asset><mesh name=\"hexagon\" vertex=\"";
  for (int top = 0; top < 2; ++top) {
    for (std::size_t k = 0; k < 6; ++k) {
      const double a = robot::mount_angle_rad(k);
      x << Vec3<double>{r * std::cos(a), r * std::sin(a), top != 0 ? 0.5 * h : -0.5 * h} << ' ';
    }
  }
  x << "\"/></asset>\n"
    << "  <worldbody>\n    <geom name=\"ground\" type=\"plane\" size=\"10 10 0.1\" contype=\"1\" conaffinity=\"2\"/>\n"
    << "    <body name=\"trunk\" pos=\"0 0 0.2\">\n      <freejoint/>\n"
    << "      <inertial pos=\"0 0 0\" mass=\"" << trunk_mass << "\" diaginertia=\"" << ixx << ' ' << ixx << ' ' << izz << "\"/>\n"
    << "      <geom type=\"mesh\" mesh=\"hexagon\" mass=\"0\"/>\n";
  const char* names[3] = {"hip", "knee", "ankle"};
  std::ostringstream actuators;
  actuators.precision(9);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const auto pts = kinematics::leg_points<double>(leg, 0.0, 0.0, 0.0);
    const std::array<Vec3<double>, 4> p{kinematics::leg_to_body(leg, {0, 0, 0}), kinematics::leg_to_body(leg, pts.knee),
                                        kinematics::leg_to_body(leg, pts.ankle), kinematics::leg_to_body(leg, pts.foot)};
    const double a = robot::mount_angle_rad(leg);
    const Vec3<double> knee_axis{std::sin(a), -std::cos(a), 0.0};  // mount · (0, −1, 0)
    const std::array<Vec3<double>, 3> axis{Vec3<double>{0, 0, static_cast<double>(kinematics::hip_axis_sign(leg))}, knee_axis, knee_axis};
    for (std::size_t j = 0; j < 3; ++j) {
      const robot::JointRange range = robot::joint_range(static_cast<robot::Joint>(j));
      const std::string indent(6 + 2 * j, ' ');
      x << indent << "<body pos=\"" << (j == 0 ? p[0] : minus(p[j], p[j - 1])) << "\">\n"
        << indent << "  <joint name=\"L" << leg + 1 << '_' << names[j] << "\" type=\"hinge\" axis=\"" << axis[j] << "\" range=\""
        << range.min_rad << ' ' << range.max_rad << "\"/>\n"
        << indent << "  <geom type=\"cylinder\" size=\"" << robot::kSegmentRadius_m << "\" fromto=\"0 0 0 " << minus(p[j + 1], p[j])
        << "\" density=\"" << density << "\"/>\n";
      if (j == 2) x << indent << "  <geom type=\"sphere\" size=\"" << robot::kFootRadius_m << "\" pos=\"" << minus(p[3], p[2]) << "\" mass=\"0\"/>\n";
      actuators << "    <motor joint=\"L" << leg + 1 << '_' << names[j] << "\" ctrllimited=\"true\" ctrlrange=\"" << -robot::kServoTorqueLimit_Nm
                << ' ' << robot::kServoTorqueLimit_Nm << "\"/>\n";
    }
    for (std::size_t j = 3; j-- > 0;) x << std::string(6 + 2 * j, ' ') << "</body>\n";
  }
  x << "    </body>\n  </worldbody>\n  <actuator>\n" << actuators.str() << "  </actuator>\n</mujoco>\n";
  return x.str();
}

MujocoRobot::MujocoRobot(const plant::PlantConfig& config, const std::array<double, 18>& q_rad, double trunk_z_m) {
  const std::string xml = mujoco_model_xml(config);
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  if (mj_makeEmptyFileVFS(&vfs, "boogie.xml", static_cast<int>(xml.size())) != 0) throw std::runtime_error("MuJoCo: no room for the model");
  std::memcpy(vfs.filedata[vfs.nfile - 1], xml.data(), xml.size());
  char error[1000] = "";
  model_ = mj_loadXML("boogie.xml", &vfs, error, sizeof error);
  mj_deleteVFS(&vfs);
  if (model_ == nullptr) throw std::runtime_error(std::string("MuJoCo: ") + error);
  data_ = mj_makeData(model_);
  data_->qpos[2] = trunk_z_m;
  for (std::size_t i = 0; i < q_rad.size(); ++i) data_->qpos[7 + i] = q_rad[i];
  mj_forward(model_, data_);
}

MujocoRobot::~MujocoRobot() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

void MujocoRobot::step(const std::array<double, 18>& tau_Nm) {
  for (std::size_t i = 0; i < tau_Nm.size(); ++i) data_->ctrl[i] = tau_Nm[i];
  mj_step(model_, data_);
}

double MujocoRobot::q_rad(std::size_t joint) const { return data_->qpos[7 + joint]; }
double MujocoRobot::qd_rad_s(std::size_t joint) const { return data_->qvel[6 + joint]; }
std::array<double, 3> MujocoRobot::trunk_position_m() const { return {data_->qpos[0], data_->qpos[1], data_->qpos[2]}; }
double MujocoRobot::total_mass_kg() const { return mj_getTotalmass(model_); }

}  // namespace boogie::bench
