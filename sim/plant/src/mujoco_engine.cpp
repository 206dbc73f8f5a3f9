// The MuJoCo engine of the plant (engine.hpp): the same robot as ode_engine.cpp, written as MJCF
// from the constants that define it (common/robot.hpp, common/kinematics.hpp, plant_config.hpp)
// and stepped by MuJoCo 2.2 (Debian's libmujoco-dev) in generalised coordinates. Where MuJoCo
// says a thing differently from ODE, docs/ARCHITECTURE.md ("Two physics engines") says how and
// what the difference measures:
// - contacts and joint stops are MuJoCo's soft constraints at the stiffest it steps stably (a
//   time constant of two steps), not the config's spring-dampers;
// - the friction cone is elliptic (ODE's pyramid is turned with the trunk for the same reason:
//   a grip that does not depend on the heading);
// - the geared rotor is the joint's armature, exact in MuJoCo's mass matrix;
// - the ground is a plane, a tilted plane or a heightfield of kMujocoGround_m a side sampled as
//   the ODE plant samples it.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "boogie/common/kinematics.hpp"
#include "engine.hpp"

namespace boogie::plant {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using kinematics::Vec3;
using robot::kNumJoints;
using robot::kNumLegs;

/// The foot sensor's window [s]: it reads the mean normal force over it. MuJoCo's contact model
/// (convex, not complementary) gives a sliding contact a separating velocity of μ times its slip,
/// so a stance foot that slides leaves the ground for a few milliseconds, again and again, at
/// the same mean force: at 1 ms steps the tripod's feet read no force 60 % of their stance
/// (duty factor 0.19 against ODE's 0.53). Over 20 ms, the issue-22 bound on contact lost in
/// stance, the load a foot carries reads as ODE's does (duty 0.52). docs/ARCHITECTURE.md, "Two
/// physics engines".
constexpr double kFootWindow_s = 0.020;

/// The heightfield's side [m]: an episode's 10 s at the fastest command is 3.5 m from the start.
/// ODE's is 20 m, sampled lazily; MuJoCo keeps every sample (at 5 mm, 10 MB a plant).
constexpr double kMujocoGround_m = 8.0;

Vec3<double> minus(const Vec3<double>& a, const Vec3<double>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }

/// Writes "x y z".
std::ostream& operator<<(std::ostream& o, const Vec3<double>& v) { return o << v.x << ' ' << v.y << ' ' << v.z; }

const char* const kJointNames[3] = {"hip", "knee", "ankle"};

/// "L<leg + 1>_<part>": a joint's, a segment's or a foot's name in the model.
std::string part_name(std::size_t leg, const char* part) {
  char name[32];
  std::snprintf(name, sizeof name, "L%zu_%s", leg + 1, part);
  return name;
}

/// The MJCF text of the robot on the config's ground. The robot is built in the zero pose (every
/// joint angle 0), world-aligned, the trunk's CG 1 m up, as the ODE engine builds it.
std::string model_xml(const PlantConfig& config, const Terrain& terrain, int hfield_samples) {
  const double r = robot::kTrunkOuterRadius_m;
  const double h = robot::kTrunkHeight_m;
  // The payload rides on the trunk, spread like it (its CG, its inertia's shape), as in ODE.
  const TrunkBody trunk = trunk_body_of_mass(trunk_body(config).mass_kg + config.payload_fraction * robot_mass_kg(config));
  const double density = config.mass_scale * robot::kAluminiumDensity_kg_m3;
  // Contacts and stops as the stiffest constraint MuJoCo steps without chatter: a time constant
  // of two steps, critically damped (its manual's lower bound). ODE's spring-dampers in solref's
  // direct form (1e6 N/m as 1e6 s⁻², MuJoCo scales it by the constraint's mass) made every foot
  // bounce in and out of contact each step (measured: docs/ARCHITECTURE.md, "Two physics engines").
  std::ostringstream stiffest_text;
  stiffest_text << 2.0 * config.step_s << " 1";
  const std::string stiffest = stiffest_text.str();
  std::ostringstream x;
  x.precision(12);
  x << "<mujoco model=\"boogie\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"auto\"/>\n"
    // PGS: every agreement figure as Newton's to three digits, 1.3x the steps a second. The
    // buffers for 100 contacts and 400 constraint rows (MuJoCo clears them at every load and
    // reset: 1500 rows cost 4 ms an episode); more throws in step().
    << "  <option timestep=\"" << config.step_s << "\" gravity=\"0 0 " << -config.gravity_mps2
    << "\" integrator=\"Euler\" cone=\"elliptic\" solver=\"PGS\"/>\n"
    << "  <size nconmax=\"100\" njmax=\"400\"/>\n"
    // Only the robot and the ground collide (contype 2 against conaffinity 2), as in ODE; at full
    // impedance (MuJoCo's default solimp would let the feet sink millimetres).
    << "  <default><geom contype=\"2\" conaffinity=\"1\" friction=\"" << config.contact.friction << " 0.005 0.0001\" solref=\""
    << stiffest << "\" solimp=\"0.99 0.99 0.001\"/>\n"
    << "    <joint armature=\"" << config.servo.reflected_inertia_kgm2 << "\" damping=\"0\" limited=\"true\" solreflimit=\"" << stiffest
    << "\" solimplimit=\"0.99 0.99 0.001\"/></default>\n"
    << "  <asset><mesh name=\"hexagon\" vertex=\"";
  for (int top = 0; top < 2; ++top) {
    for (std::size_t k = 0; k < 6; ++k) {
      const double a = robot::mount_angle_rad(k);
      x << Vec3<double>{r * std::cos(a), r * std::sin(a), top != 0 ? 0.5 * h : -0.5 * h} << ' ';
    }
  }
  x << "\"/>";
  const double half = 0.5 * kMujocoGround_m;
  if (terrain.is_heightfield()) {
    x << "<hfield name=\"ground\" nrow=\"" << hfield_samples << "\" ncol=\"" << hfield_samples << "\" size=\"" << half << ' ' << half << ' '
      << std::max(terrain.max_height_m(), 1e-6) << " 0.1\"/>";
  }
  x << "</asset>\n  <worldbody>\n";
  const TerrainConfig& t = config.terrain;
  if (terrain.is_heightfield()) {
    x << "    <geom name=\"ground\" type=\"hfield\" hfield=\"ground\" contype=\"1\" conaffinity=\"2\"/>\n";
  } else {
    // A plane through the origin; a slope's normal (−sin a, 0, cos a) is z turned by −a about y.
    const double a = t.kind == TerrainKind::kSlope ? t.slope_rad : 0.0;
    x << "    <geom name=\"ground\" type=\"plane\" size=\"0 0 1\" euler=\"0 " << -a << " 0\" contype=\"1\" conaffinity=\"2\"/>\n";
  }
  x << "    <body name=\"trunk\" pos=\"0 0 1\">\n      <freejoint/>\n"
    << "      <inertial pos=\"0 0 0\" mass=\"" << trunk.mass_kg << "\" diaginertia=\"" << trunk.ixx_kgm2 << ' ' << trunk.ixx_kgm2 << ' '
    << trunk.izz_kgm2 << "\"/>\n"
    << "      <geom name=\"trunk\" type=\"mesh\" mesh=\"hexagon\" mass=\"0\"/>\n";
  for (std::size_t leg = 0; leg < kNumLegs; ++leg) {
    const auto pts = kinematics::leg_points<double>(leg, 0.0, 0.0, 0.0);
    const std::array<Vec3<double>, 4> p{kinematics::leg_to_body(leg, {0, 0, 0}), kinematics::leg_to_body(leg, pts.knee),
                                        kinematics::leg_to_body(leg, pts.ankle), kinematics::leg_to_body(leg, pts.foot)};
    const double a = robot::mount_angle_rad(leg);
    const Vec3<double> knee_axis{std::sin(a), -std::cos(a), 0.0};  // mount · (0, −1, 0): knee > 0 raises the femur
    const std::array<Vec3<double>, 3> axis{Vec3<double>{0, 0, static_cast<double>(kinematics::hip_axis_sign(leg))}, knee_axis, knee_axis};
    for (std::size_t j = 0; j < 3; ++j) {
      const robot::JointRange range = robot::joint_range(static_cast<robot::Joint>(j));
      const std::string indent(6 + 2 * j, ' ');
      const std::string name = part_name(leg, kJointNames[j]);
      x << indent << "<body pos=\"" << (j == 0 ? p[0] : minus(p[j], p[j - 1])) << "\">\n"
        << indent << "  <joint name=\"" << name << "\" type=\"hinge\" axis=\"" << axis[j] << "\" range=\"" << range.min_rad << ' '
        << range.max_rad << "\"/>\n"
        << indent << "  <geom name=\"" << name << "\" type=\"cylinder\" size=\"" << robot::kSegmentRadius_m << "\" fromto=\"0 0 0 "
        << minus(p[j + 1], p[j]) << "\" density=\"" << density << "\"/>\n";
      if (j == 2) {
        x << indent << "  <geom name=\"" << part_name(leg, "foot") << "\" type=\"sphere\" size=\"" << robot::kFootRadius_m << "\" pos=\"" << minus(p[3], p[2]) << "\" mass=\"0\"/>\n";
      }
    }
    for (std::size_t j = 3; j-- > 0;) x << std::string(6 + 2 * j, ' ') << "</body>\n";
  }
  x << "    </body>\n  </worldbody>\n</mujoco>\n";
  return x.str();
}

/// MuJoCo's warnings are read from mjData's counters after each step (step() throws on the ones
/// that matter); its default handler would print them and append them to MUJOCO_LOG.TXT.
void quiet_warning(const char*) {}

/// Loads `xml`. MuJoCo's XML compiler is not thread-safe: one load at a time.
mjModel* load(const std::string& xml) {
  static std::once_flag quiet;
  std::call_once(quiet, [] { mju_user_warning = &quiet_warning; });
  static std::mutex loading;
  const std::lock_guard<std::mutex> lock(loading);
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  if (mj_makeEmptyFileVFS(&vfs, "boogie.xml", static_cast<int>(xml.size())) != 0) throw std::runtime_error("MuJoCo: no room for the model");
  std::memcpy(vfs.filedata[vfs.nfile - 1], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML("boogie.xml", &vfs, error, sizeof error);
  mj_deleteVFS(&vfs);
  if (m == nullptr) throw std::runtime_error(std::string("MuJoCo could not load the robot: ") + error);
  return m;
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

class MujocoEngine final : public Engine {
 public:
  MujocoEngine(const PlantConfig& config, const Terrain& terrain) {
    if (config.foot != FootShape::kHemisphere) throw std::invalid_argument("plant: the MuJoCo engine has only the hemisphere foot");
    if (config.stepper != Stepper::kWorldStep) throw std::invalid_argument("plant: the quick step is ODE's; MuJoCo has its own solver");
    const int samples = terrain.is_heightfield() ? static_cast<int>(std::lround(kMujocoGround_m / terrain.sample_step_m())) + 1 : 0;
    model_.reset(load(model_xml(config, terrain, samples)));
    if (samples > 0) fill_heightfield(terrain, samples);
    data_.reset(mj_makeData(model_.get()));
    if (!data_) throw std::runtime_error("MuJoCo: no memory for the robot's data");
    load_.assign(static_cast<std::size_t>(std::max(1L, std::lround(kFootWindow_s / config.step_s))), LegArray{});
    trunk_ = mj_name2id(model_.get(), mjOBJ_BODY, "trunk");
    kind_.assign(static_cast<std::size_t>(model_->ngeom), Kind::kGround);
    leg_.assign(static_cast<std::size_t>(model_->ngeom), 0);
    kind_[static_cast<std::size_t>(mj_name2id(model_.get(), mjOBJ_GEOM, "trunk"))] = Kind::kTrunk;
    for (std::size_t leg = 0; leg < kNumLegs; ++leg) {
      for (const char* j : kJointNames) tag(part_name(leg, j), Kind::kSegment, leg);
      tag(part_name(leg, "foot"), Kind::kFoot, leg);
    }
  }


  void place(const JointArray& q, const Vector3d& base) override {
    mj_resetData(model_.get(), data_.get());
    for (int k = 0; k < 3; ++k) data_->qpos[k] = base[k];
    data_->qpos[3] = 1.0;  // identity quaternion (w, x, y, z)
    for (std::size_t i = 0; i < kNumJoints; ++i) data_->qpos[7 + i] = q[i];
    mj_forward(model_.get(), data_.get());
    raw_ = EngineState{};
    load_next_ = 0;
    load_filled_ = 0;
    read_bodies();
  }

  void step(const JointArray& tau, const Vector3d& trunk_force) override {
    for (std::size_t i = 0; i < kNumJoints; ++i) data_->qfrc_applied[6 + i] = tau[i];
    for (int k = 0; k < 3; ++k) data_->xfrc_applied[6 * trunk_ + k] = trunk_force[k];
    mj_step(model_.get(), data_.get());
    for (const int w : {mjWARN_BADQACC, mjWARN_BADQVEL, mjWARN_BADQPOS, mjWARN_CONTACTFULL, mjWARN_CNSTRFULL}) {
      if (data_->warning[w].number > 0) {
        char what[96];
        std::snprintf(what, sizeof what, "MuJoCo: %s at t = %.3f s",
                      w == mjWARN_CONTACTFULL || w == mjWARN_CNSTRFULL ? "too many contacts" : "the simulation diverged", data_->time);
        throw std::runtime_error(what);
      }
    }
    read_bodies();
    read_contacts();
  }

  void read(EngineState& out) const override { out = raw_; }

  double total_mass_kg() const override { return mj_getTotalmass(model_.get()); }
  double trunk_mass_kg() const override { return model_->body_mass[trunk_]; }
  Matrix3d trunk_inertia_kgm2() const override {
    const mjtNum* i = model_->body_inertia + 3 * trunk_;  // principal, along the trunk's axes (diaginertia)
    return Eigen::Vector3d(i[0], i[1], i[2]).asDiagonal();
  }

 private:
  enum class Kind : std::uint8_t { kGround, kTrunk, kSegment, kFoot };

  void tag(const std::string& name, Kind kind, std::size_t leg) {
    const int id = mj_name2id(model_.get(), mjOBJ_GEOM, name.c_str());
    kind_[static_cast<std::size_t>(id)] = kind;
    leg_[static_cast<std::size_t>(id)] = leg;
  }

  /// MuJoCo's heightfield: row r at y = −half + r·step, column c at x = −half + c·step, each
  /// sample a fraction of the elevation (the terrain's highest point).
  void fill_heightfield(const Terrain& terrain, int n) {
    const double half = 0.5 * kMujocoGround_m;
    const double step = kMujocoGround_m / (n - 1);
    const double top = std::max(terrain.max_height_m(), 1e-6);
    float* data = model_->hfield_data + model_->hfield_adr[0];
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) {
        data[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(c)] =
            static_cast<float>(terrain.height(-half + c * step, -half + r * step) / top);
      }
    }
  }

  /// qpos and qvel are the state after the step (mjData's positions of bodies are the step's start).
  void read_bodies() {
    raw_.position_m = {data_->qpos[0], data_->qpos[1], data_->qpos[2]};  // the trunk's frame is its CG
    raw_.attitude = Eigen::Quaterniond(data_->qpos[3], data_->qpos[4], data_->qpos[5], data_->qpos[6]).normalized();
    raw_.velocity_mps = {data_->qvel[0], data_->qvel[1], data_->qvel[2]};
    // A free joint's angular velocity is in the body's frame.
    raw_.angular_rate_world_rad_s = raw_.attitude * Vector3d(data_->qvel[3], data_->qvel[4], data_->qvel[5]);
    for (std::size_t i = 0; i < kNumJoints; ++i) {
      raw_.q_rad[i] = data_->qpos[7 + i];
      raw_.qd_rad_s[i] = data_->qvel[6 + i];
    }
  }

  /// The contacts of the step just taken (found at its start, as ODE's are).
  void read_contacts() {
    raw_.foot_force_N = {};
    raw_.trunk_contact = false;
    raw_.leg_contact = false;
    raw_.max_penetration_m = 0.0;
    for (int k = 0; k < data_->ncon; ++k) {
      const mjContact& c = data_->contact[k];
      std::size_t g = static_cast<std::size_t>(c.geom1);
      if (kind_[g] == Kind::kGround) g = static_cast<std::size_t>(c.geom2);
      raw_.max_penetration_m = std::max(raw_.max_penetration_m, -c.dist);
      if (kind_[g] == Kind::kTrunk) raw_.trunk_contact = true;
      if (kind_[g] == Kind::kSegment) raw_.leg_contact = true;
      if (kind_[g] == Kind::kFoot) {
        mjtNum f[6];
        mj_contactForce(model_.get(), data_.get(), k, f);  // the contact's frame: normal first
        raw_.foot_force_N[leg_[g]] += std::abs(f[0]);
      }
    }
    // The foot sensor: the mean normal force over the last kFootWindow_s (why: that constant).
    load_[load_next_] = raw_.foot_force_N;
    load_next_ = (load_next_ + 1) % load_.size();
    load_filled_ = std::min(load_filled_ + 1, load_.size());
    LegArray mean{};
    for (std::size_t k = 0; k < load_filled_; ++k)
      for (std::size_t leg = 0; leg < kNumLegs; ++leg) mean[leg] += load_[k][leg];
    for (double& f : mean) f /= static_cast<double>(load_filled_);
    raw_.foot_force_N = mean;
  }

  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
  int trunk_ = 0;
  std::vector<Kind> kind_;         ///< by geom id
  std::vector<std::size_t> leg_;   ///< by geom id
  EngineState raw_;
  std::vector<LegArray> load_;  ///< each foot's normal force over the last kFootWindow_s, a ring
  std::size_t load_next_ = 0;
  std::size_t load_filled_ = 0;
};

}  // namespace

std::unique_ptr<Engine> make_mujoco_engine(const PlantConfig& config, const Terrain& terrain) {
  return std::make_unique<MujocoEngine>(config, terrain);
}

}  // namespace boogie::plant
