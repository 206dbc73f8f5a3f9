// The ODE engine of the plant (engine.hpp): the thesis' model of chapter 5 in ODE's maximal
// coordinates. Trunk and 18 cylinder segments on hinges with soft stops, the geared rotors as
// one-axis angular motors, sphere feet, a plane or a lazily sampled heightfield for the ground.
#include <ode/ode.h>
#include <ode/threading_impl.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "boogie/common/kinematics.hpp"
#include "engine.hpp"

namespace boogie::plant {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using robot::Joint;
using robot::kNumJoints;
using robot::kNumLegs;

constexpr double kPi = robot::kPi;

/// What a geom is, for the contact callback.
struct GeomTag {
  enum class Kind : std::uint8_t { kGround, kTrunk, kSegment, kFoot } kind;
  std::size_t leg = 0;
};

/// ODE once per process, and its per-thread data once per thread (a plant may be built and
/// stepped in any thread, one thread per plant: the trainer's workers each run their own).
void init_ode_for_this_thread() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (dInitODE2(0) == 0) throw std::runtime_error("ODE failed to initialise");
  });
  // dAllocateMaskAll is an enum of all ones; the call takes it as unsigned.
  thread_local const bool allocated = dAllocateODEDataForThread(static_cast<unsigned>(dAllocateMaskAll)) != 0;
  if (!allocated) throw std::runtime_error("ODE could not allocate its data for this thread");
}

Vector3d to_eigen(const dReal* v) { return {v[0], v[1], v[2]}; }

void set_rotation(dBodyID body, const Matrix3d& m) {
  dMatrix3 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[i * 4 + j] = m(i, j);
    r[i * 4 + 3] = 0.0;
  }
  dBodySetRotation(body, r);
}

Vector3d vec(const kinematics::Vec3<double>& v) { return {v.x, v.y, v.z}; }

/// A spring k and damper c as an ODE soft constraint at step h (ODE manual):
/// ERP = hk/(hk + c), CFM = 1/(hk + c).
struct SoftConstraint {
  double erp;
  double cfm;
};
SoftConstraint spring_damper(double h_s, double k, double c) {
  const double hk = h_s * k;
  return {hk / (hk + c), 1.0 / (hk + c)};
}

/// Body-frame position of a leg-frame point.
Vector3d body_point(std::size_t leg, const kinematics::Vec3<double>& p) { return vec(kinematics::leg_to_body(leg, p)); }

class OdeEngine final : public Engine {
 public:
  OdeEngine(const PlantConfig& c, const Terrain& t) : config(c), terrain(t) {
    init_ode_for_this_thread();
    world = dWorldCreate();
    // ODE's default stepping "threading" is one object shared by every world: plants stepped in
    // different threads corrupt it. Each world gets its own (single-threaded) implementation.
    threading = dThreadingAllocateSelfThreadedImplementation();
    dWorldSetStepThreadingImplementation(world, dThreadingImplementationGetFunctions(threading), threading);
    space = dSimpleSpaceCreate(nullptr);
    contacts = dJointGroupCreate(0);
    dWorldSetGravity(world, 0.0, 0.0, -config.gravity_mps2);
    dWorldSetERP(world, 0.2);
    dWorldSetCFM(world, 1e-9);
    dWorldSetQuickStepNumIterations(world, config.quick_step_iterations);
    const SoftConstraint contact = spring_damper(config.step_s, config.contact.stiffness_N_per_m, config.contact.damping_Ns_per_m);
    contact_erp = contact.erp;
    contact_cfm = contact.cfm;
    feedback.resize(512);
    foot_contacts.reserve(512);
    build_ground();
    build_robot();
  }

  ~OdeEngine() override {
    for (dGeomID g : geoms) dGeomDestroy(g);
    if (ground) dGeomDestroy(ground);
    if (heightfield) dGeomHeightfieldDataDestroy(heightfield);
    dJointGroupDestroy(contacts);
    dSpaceDestroy(space);
    dWorldDestroy(world);
    dThreadingFreeImplementation(threading);
  }
  OdeEngine(const OdeEngine&) = delete;
  OdeEngine& operator=(const OdeEngine&) = delete;

  void place(const JointArray& q, const Vector3d& base) override {
    place_bodies(q, base);
    foot_contacts.clear();  // no contact joints exist until the next step
    raw = EngineState{};
    read_bodies();
  }

  void step(const JointArray& tau, const Vector3d& trunk_force) override {
    raw.trunk_contact = false;
    raw.leg_contact = false;
    raw.max_penetration_m = 0.0;
    foot_contacts.clear();
    dSpaceCollide(space, this, &near_callback);
    for (std::size_t i = 0; i < kNumJoints; ++i) {
      dJointAddHingeTorque(hinge[i], tau[i]);
      if (rotor[i] != nullptr) dJointSetAMotorParam(rotor[i], dParamVel, dJointGetHingeAngleRate(hinge[i]));
    }
    if (!trunk_force.isZero()) dBodyAddForce(trunk, trunk_force.x(), trunk_force.y(), trunk_force.z());
    if (config.stepper == Stepper::kQuickStep) {
      dWorldQuickStep(world, config.step_s);
    } else {
      dWorldStep(world, config.step_s);
    }
    read_bodies();
    dJointGroupEmpty(contacts);
  }

  void read(EngineState& out) const override { out = raw; }

  double total_mass_kg() const override { return mass_kg(); }

  double trunk_mass_kg() const override {
    dMass m;
    dBodyGetMass(trunk, &m);
    return m.mass;
  }

  Matrix3d trunk_inertia_kgm2() const override {
    dMass m;
    dBodyGetMass(trunk, &m);
    Matrix3d i;
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) i(p, q) = m.I[p * 4 + q];
    return i;
  }

 private:
  PlantConfig config;
  const Terrain& terrain;
  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contacts = nullptr;
  dGeomID ground = nullptr;
  dHeightfieldDataID heightfield = nullptr;
  double grid_size_m = 0.0;  ///< heightfield: side of the square
  double grid_step_m = 0.0;  ///< heightfield: spacing of its samples

  dBodyID trunk = nullptr;
  std::array<dBodyID, kNumJoints> segment{};  ///< coxa, femur, tibia of each leg (joint index order)
  std::array<dJointID, kNumJoints> hinge{};
  std::array<dJointID, kNumJoints> rotor{};  ///< the geared rotor's inertia, in joint space
  std::vector<dGeomID> geoms;
  std::vector<GeomTag> tags;
  std::vector<std::array<dReal, 3>> convex_points;
  std::vector<dReal> convex_planes;
  std::vector<unsigned> convex_polygons;

  std::vector<dJointFeedback> feedback;  // reserved once: pointers into it must stay valid
  struct FootContact {
    std::size_t leg;
    std::size_t feedback;
    Vector3d normal;
  };
  std::vector<FootContact> foot_contacts;

  double contact_erp = 0.0;
  double contact_cfm = 0.0;
  dThreadingImplementationID threading = nullptr;
  EngineState raw;

  void add_geom(dGeomID g, GeomTag tag) {
    geoms.push_back(g);
    tags.push_back(tag);
  }

  void finish_tags() {
    for (std::size_t i = 0; i < geoms.size(); ++i) dGeomSetData(geoms[i], &tags[i]);
  }

  /// The bodies' mass: the trunk's and the 18 segments'.
  double mass_kg() const {
    dMass m;
    dBodyGetMass(trunk, &m);
    double total = m.mass;
    for (dBodyID b : segment) {
      dBodyGetMass(b, &m);
      total += m.mass;
    }
    return total;
  }
  void build_ground() {
    static GeomTag ground_tag{GeomTag::Kind::kGround, 0};
    const TerrainConfig& t = config.terrain;
    if (terrain.is_heightfield()) {
      // A 20 m square on the terrain's samples (20 m / 5 mm: 4001 a side, read lazily).
      const double size = 20.0;
      const int n = static_cast<int>(std::lround(size / terrain.sample_step_m())) + 1;
      heightfield = dGeomHeightfieldDataCreate();
      grid_size_m = size;
      grid_step_m = size / (n - 1);
      // ODE samples the heights lazily, during collision, through this callback; `this` is its
      // user data. The heightfield lies in its local XZ plane (Y up): local x = world x, and
      // local z = world −y after the +90° turn about x below.
      struct Sampler {
        static dReal height(void* user, int xi, int zi) {
          const auto* self = static_cast<const OdeEngine*>(user);
          const double x = -0.5 * self->grid_size_m + xi * self->grid_step_m;
          const double z_local = -0.5 * self->grid_size_m + zi * self->grid_step_m;
          return self->terrain.height(x, -z_local);
        }
      };
      dGeomHeightfieldDataBuildCallback(heightfield, this, &Sampler::height, size, size, n, n, 1.0, 0.0, 0.1, 0);
      dGeomHeightfieldDataSetBounds(heightfield, terrain.min_height_m(), terrain.max_height_m());
      ground = dCreateHeightfield(space, heightfield, 1);
      dMatrix3 r;
      dRFromAxisAndAngle(r, 1.0, 0.0, 0.0, 0.5 * kPi);
      dGeomSetRotation(ground, r);
    } else if (t.kind == TerrainKind::kSlope) {
      const double a = t.slope_rad;
      ground = dCreatePlane(space, -std::sin(a), 0.0, std::cos(a), 0.0);
    } else {
      ground = dCreatePlane(space, 0.0, 0.0, 1.0, 0.0);
    }
    dGeomSetData(ground, &ground_tag);
  }

  void build_trunk() {
    trunk = dBodyCreate(world);
    const double r = robot::kTrunkOuterRadius_m;
    const double h = robot::kTrunkHeight_m;
    const TrunkBody body = trunk_body(config);
    dMass m;
    dMassSetZero(&m);
    dMassSetParameters(&m, body.mass_kg, 0, 0, 0, body.ixx_kgm2, body.ixx_kgm2, body.izz_kgm2, 0, 0, 0);
    dBodySetMass(trunk, &m);
    // Collision: the same prism as a convex hull; vertices at the leg mount angles.
    for (int k = 0; k < 6; ++k) {
      const double a = robot::mount_angle_rad(static_cast<std::size_t>(k));
      convex_points.push_back({r * std::cos(a), r * std::sin(a), 0.5 * h});
    }
    for (int k = 0; k < 6; ++k) {
      const double a = robot::mount_angle_rad(static_cast<std::size_t>(k));
      convex_points.push_back({r * std::cos(a), r * std::sin(a), -0.5 * h});
    }
    const double apothem = r * std::cos(kPi / 6.0);
    for (int k = 0; k < 6; ++k) {
      const double a = robot::mount_angle_rad(static_cast<std::size_t>(k)) + kPi / 6.0;
      convex_planes.insert(convex_planes.end(), {std::cos(a), std::sin(a), 0.0, apothem});
    }
    convex_planes.insert(convex_planes.end(), {0.0, 0.0, 1.0, 0.5 * h, 0.0, 0.0, -1.0, 0.5 * h});
    for (unsigned k = 0; k < 6; ++k) {  // side k: top k, top k+1, bottom k+1, bottom k (outside view)
      const unsigned n = (k + 1) % 6;
      convex_polygons.insert(convex_polygons.end(), {4u, n, k, 6 + k, 6 + n});
    }
    convex_polygons.insert(convex_polygons.end(), {6u, 0, 1, 2, 3, 4, 5});
    convex_polygons.insert(convex_polygons.end(), {6u, 11, 10, 9, 8, 7, 6});
    dGeomID g = dCreateConvex(space, convex_planes.data(), 8, &convex_points[0][0], 12, convex_polygons.data());
    dGeomSetBody(g, trunk);
    add_geom(g, {GeomTag::Kind::kTrunk, 0});
  }

  /// Rotation of a segment body: local z along the segment, local y along the leg's knee axis.
  static Matrix3d segment_rotation(const Vector3d& along, const Vector3d& knee_axis) {
    const Vector3d e3 = along.normalized();
    const Vector3d e2 = (knee_axis - knee_axis.dot(e3) * e3).normalized();
    Matrix3d m;
    m.col(0) = e2.cross(e3);
    m.col(1) = e2;
    m.col(2) = e3;
    return m;
  }

  void build_robot() {
    build_trunk();
    const double rho = robot::kAluminiumDensity_kg_m3;
    const double rs = robot::kSegmentRadius_m;
    const std::array<double, 3> length{robot::kCoxaLength_m, robot::kFemurLength_m, robot::kTibiaLength_m};
    for (std::size_t leg = 0; leg < kNumLegs; ++leg) {
      for (std::size_t j = 0; j < 3; ++j) {
        const std::size_t i = leg * 3 + j;
        segment[i] = dBodyCreate(world);
        dMass m;
        dMassSetCylinderTotal(&m, config.mass_scale * rho * kPi * rs * rs * length[j], 3, rs, length[j]);
        dBodySetMass(segment[i], &m);
        dGeomID g = dCreateCylinder(space, rs, length[j]);
        dGeomSetBody(g, segment[i]);
        add_geom(g, {GeomTag::Kind::kSegment, leg});
      }
      // Feet on the tibia's far end (local +z).
      const dBodyID tibia = segment[leg * 3 + 2];
      const double half = 0.5 * robot::kTibiaLength_m;
      if (config.foot == FootShape::kHemisphere) {
        dGeomID f = dCreateSphere(space, robot::kFootRadius_m);
        dGeomSetBody(f, tibia);
        dGeomSetOffsetPosition(f, 0, 0, half);
        add_geom(f, {GeomTag::Kind::kFoot, leg});
      } else {
        const double rc = 0.002;
        const double off = robot::kFootRadius_m - rc;  // the cross spans the single foot's width
        const std::array<std::array<double, 2>, 5> at{{{0, 0}, {off, 0}, {-off, 0}, {0, off}, {0, -off}}};
        for (const auto& p : at) {
          dGeomID f = dCreateSphere(space, rc);
          dGeomSetBody(f, tibia);
          dGeomSetOffsetPosition(f, p[0], p[1], half + robot::kFootRadius_m - rc);
          add_geom(f, {GeomTag::Kind::kFoot, leg});
        }
      }
    }
    finish_tags();
    if (config.payload_fraction > 0.0) {  // on the trunk, spread like it: its CG, its inertia's shape
      const double robot_kg = mass_kg();
      dMass m;
      dBodyGetMass(trunk, &m);
      dMassAdjust(&m, m.mass + config.payload_fraction * robot_kg);
      dBodySetMass(trunk, &m);
    }

    // Hinges, created in the zero pose (all joint angles 0) so that ODE's zero is ours.
    place_bodies(JointArray{}, Vector3d(0, 0, 1.0));
    for (std::size_t leg = 0; leg < kNumLegs; ++leg) {
      const auto pts = kinematics::leg_points<double>(leg, 0.0, 0.0, 0.0);
      const Matrix3d mount = Eigen::AngleAxisd(robot::mount_angle_rad(leg), Vector3d::UnitZ()).toRotationMatrix();
      const Vector3d hip_axis = Vector3d(0, 0, kinematics::hip_axis_sign(leg));
      const Vector3d knee_axis = mount * Vector3d(0, -1, 0);  // −y_leg: knee > 0 raises the femur
      const Vector3d base(0, 0, 1.0);
      const std::array<Vector3d, 3> anchor{base + body_point(leg, {0, 0, 0}), base + body_point(leg, pts.knee),
                                           base + body_point(leg, pts.ankle)};
      const std::array<Vector3d, 3> axis{hip_axis, knee_axis, knee_axis};
      for (std::size_t j = 0; j < 3; ++j) {
        const std::size_t i = leg * 3 + j;
        const dBodyID parent = j == 0 ? trunk : segment[i - 1];
        hinge[i] = dJointCreateHinge(world, nullptr);
        dJointAttach(hinge[i], parent, segment[i]);
        dJointSetHingeAnchor(hinge[i], anchor[j].x(), anchor[j].y(), anchor[j].z());
        // ODE measures a hinge's angle, and applies dJointAddHingeTorque, as body 1 (the parent)
        // turning about the axis relative to body 2; our angles are the child's turn about
        // our axis, so ODE is given the opposite axis.
        dJointSetHingeAxis(hinge[i], -axis[j].x(), -axis[j].y(), -axis[j].z());
        const robot::JointRange range = robot::joint_range(static_cast<Joint>(j));
        dJointSetHingeParam(hinge[i], dParamLoStop, range.min_rad);
        dJointSetHingeParam(hinge[i], dParamHiStop, range.max_rad);
        const SoftConstraint stop = spring_damper(config.step_s, config.stops.stiffness_Nm_per_rad, config.stops.damping_Nms_per_rad);
        dJointSetHingeParam(hinge[i], dParamStopERP, stop.erp);
        dJointSetHingeParam(hinge[i], dParamStopCFM, stop.cfm);
        dJointSetHingeParam(hinge[i], dParamBounce, 0.0);
        if (config.servo.reflected_inertia_kgm2 > 0.0) rotor[i] = add_rotor(parent, segment[i], hinge[i]);
      }
    }
  }

  /// The geared rotor as joint-space inertia (an "armature"): a one-axis angular motor between the
  /// hinge's two bodies. Its row solves ω_after = ω_before − CFM·λ for the joint's relative rate;
  /// with the target ω_before (set every step) and CFM = h/J it applies λ = J·(ω_before − ω_after)/h,
  /// the torque that accelerates a rotor of reflected inertia J, implicitly and about the joint
  /// only (a real rotor spins N times as fast as its joint; the trunk's own rotation hardly spins
  /// it). ODE has no armature of its own, and the hinge's own motor row cannot carry it: at a stop
  /// ODE turns that row into a constant torque.
  dJointID add_rotor(dBodyID parent, dBodyID child, dJointID hinge_joint) {
    dJointID m = dJointCreateAMotor(world, nullptr);
    dJointAttach(m, parent, child);
    dJointSetAMotorMode(m, dAMotorUser);
    dJointSetAMotorNumAxes(m, 1);
    dVector3 a;
    dJointGetHingeAxis(hinge_joint, a);
    dJointSetAMotorAxis(m, 0, 1, a[0], a[1], a[2]);
    dJointSetAMotorParam(m, dParamFMax, dInfinity);  // never binding: J·Δω/h stays far below
    dJointSetAMotorParam(m, dParamCFM, config.step_s / config.servo.reflected_inertia_kgm2);
    return m;
  }

  /// Puts every body where the joint angles say, trunk level with its CG at `base`.
  void place_bodies(const JointArray& q, const Vector3d& base) {
    dBodySetPosition(trunk, base.x(), base.y(), base.z());
    set_rotation(trunk, Matrix3d::Identity());
    dBodySetLinearVel(trunk, 0, 0, 0);
    dBodySetAngularVel(trunk, 0, 0, 0);
    for (std::size_t leg = 0; leg < kNumLegs; ++leg) {
      const std::size_t i0 = leg * 3;
      const auto pts = kinematics::leg_points<double>(leg, q[i0], q[i0 + 1], q[i0 + 2]);
      const Matrix3d mount = Eigen::AngleAxisd(robot::mount_angle_rad(leg), Vector3d::UnitZ()).toRotationMatrix();
      const double yaw = kinematics::hip_axis_sign(leg) * q[i0];
      const Vector3d knee_axis = mount * Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Vector3d(0, -1, 0);
      const std::array<Vector3d, 4> p{base + body_point(leg, {0, 0, 0}), base + body_point(leg, pts.knee),
                                      base + body_point(leg, pts.ankle), base + body_point(leg, pts.foot)};
      for (std::size_t j = 0; j < 3; ++j) {
        const Vector3d mid = 0.5 * (p[j] + p[j + 1]);
        dBodySetPosition(segment[i0 + j], mid.x(), mid.y(), mid.z());
        set_rotation(segment[i0 + j], segment_rotation(p[j + 1] - p[j], knee_axis));
        dBodySetLinearVel(segment[i0 + j], 0, 0, 0);
        dBodySetAngularVel(segment[i0 + j], 0, 0, 0);
      }
    }
  }

  static void near_callback(void* data, dGeomID a, dGeomID b) {
    static_cast<OdeEngine*>(data)->collide(a, b);
  }

  void collide(dGeomID a, dGeomID b) {
    GeomTag* ta = static_cast<GeomTag*>(dGeomGetData(a));
    GeomTag* tb = static_cast<GeomTag*>(dGeomGetData(b));
    // Only robot-ground pairs; self-collision is not modelled (as in the thesis).
    if ((ta->kind == GeomTag::Kind::kGround) == (tb->kind == GeomTag::Kind::kGround)) return;
    if (ta->kind == GeomTag::Kind::kGround) {
      std::swap(a, b);
      std::swap(ta, tb);
    }
    constexpr int kMax = 8;
    dContact contact[kMax];
    const int n = dCollide(a, b, kMax, &contact[0].geom, sizeof(dContact));
    if (n <= 0) return;
    if (ta->kind == GeomTag::Kind::kTrunk) raw.trunk_contact = true;
    if (ta->kind == GeomTag::Kind::kSegment) raw.leg_contact = true;
    // ODE's friction is a pyramid, its edges along the first friction direction and the normal ×
    // it; left to ODE (dPlaneSpace), they are the world's y and x on level ground, so the grip
    // depended on the heading: after a quarter turn the same gait yawed back by 0.06 rad/s. The
    // pyramid turns with the trunk instead: fdir1 = heading × normal, which is ODE's own −y at
    // heading 0.
    const dReal* r = dBodyGetRotation(trunk);
    const Vector3d heading(r[0], r[4], r[8]);  // the trunk's x axis in the world
    for (int k = 0; k < n; ++k) {
      dContact& c = contact[k];
      c.surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
      const Vector3d fdir = heading.cross(to_eigen(c.geom.normal));
      if (fdir.norm() > 1e-6) {
        const Vector3d u = fdir.normalized();
        c.surface.mode |= dContactFDir1;
        c.fdir1[0] = u.x();
        c.fdir1[1] = u.y();
        c.fdir1[2] = u.z();
      }
      c.surface.mu = config.contact.friction;
      c.surface.soft_erp = contact_erp;
      c.surface.soft_cfm = contact_cfm;
      raw.max_penetration_m = std::max(raw.max_penetration_m, static_cast<double>(c.geom.depth));
      dJointID j = dJointCreateContact(world, contacts, &c);
      dJointAttach(j, dGeomGetBody(a), nullptr);
      if (ta->kind == GeomTag::Kind::kFoot && foot_contacts.size() < feedback.size()) {
        const std::size_t f = foot_contacts.size();
        dJointSetFeedback(j, &feedback[f]);
        foot_contacts.push_back({ta->leg, f, to_eigen(c.geom.normal)});
      }
    }
  }

  void read_bodies() {
    raw.position_m = to_eigen(dBodyGetPosition(trunk));
    const dReal* q = dBodyGetQuaternion(trunk);  // w, x, y, z
    raw.attitude = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    raw.velocity_mps = to_eigen(dBodyGetLinearVel(trunk));
    raw.angular_rate_world_rad_s = to_eigen(dBodyGetAngularVel(trunk));
    for (std::size_t i = 0; i < kNumJoints; ++i) {
      raw.q_rad[i] = dJointGetHingeAngle(hinge[i]);
      raw.qd_rad_s[i] = dJointGetHingeAngleRate(hinge[i]);
    }
    raw.foot_force_N = {};
    for (const FootContact& c : foot_contacts) {
      const dJointFeedback& fb = feedback[c.feedback];
      raw.foot_force_N[c.leg] += std::abs(to_eigen(fb.f1).dot(c.normal));
    }
  }
};

}  // namespace

std::unique_ptr<Engine> make_ode_engine(const PlantConfig& config, const Terrain& terrain) {
  return std::make_unique<OdeEngine>(config, terrain);
}

}  // namespace boogie::plant
