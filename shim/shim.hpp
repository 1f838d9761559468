// stsbio shim: the Simbody system that a compiled stsbio Model drives.
//
// The Python side (stsbio/compile.py) validates everything and then calls the builder
// methods below in topological order; the query methods take q and u in *coordinate order*
// (stsbio's coordinate list) and map them to Simbody's q/u slots (Euler-angle Ball/Free
// mobilizers have one unused q slot each, so nq >= n_coordinates == nu).
#pragma once

#include "Simbody.h"

#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace stsbio {

// A function descriptor: OpenSim function equivalents (see functions.cpp).
enum FunctionKind : int {
    FN_CONSTANT = 0,     // params: [value]
    FN_LINEAR = 1,       // params: [slope, intercept]
    FN_SIMM_SPLINE = 2,  // params: [x0..xn-1, y0..yn-1]
    FN_PIECEWISE_LINEAR = 3,  // params: [x..., y...]
    FN_POLYNOMIAL = 4,   // params: coefficients, highest power first
    FN_MULTIPLIER = 5,   // params: [scale]; inner: function id
};

struct FunctionSpec {
    int kind = FN_CONSTANT;
    std::vector<double> params;
    int inner = -1;
};

// Evaluates a 1-argument function descriptor (value and derivatives up to order 2).
class ScalarFunction {
public:
    virtual ~ScalarFunction() = default;
    virtual double value(double x) const = 0;
    virtual double deriv(double x, int order) const = 0;
};

std::unique_ptr<ScalarFunction> make_scalar_function(const std::vector<FunctionSpec>& table, int id);
// A new SimTK::Function with `nargs` arguments (0 for constants without coordinates,
// 1 otherwise). Ownership passes to the caller (Simbody mobilizers take ownership).
SimTK::Function* make_simtk_function(const std::vector<FunctionSpec>& table, int id, int nargs);
// SimTK::Function of (x_indep, x_dep): scale*f(x_indep) - x_dep (OpenSim's coupler form).
SimTK::Function* make_coupler_function(const std::vector<FunctionSpec>& table, int id);

// A CustomJoint as a native mobilizer (joint_mapping.cpp): X_FM(q) = A * X_native(q') * C,
// q'[slot[j]] = q[j] (mobility j of the joint in stsbio's numbering).
struct NativeJoint {
    enum Type { PIN, SLIDER, PLANAR, GIMBAL, BUSHING } type = PIN;
    SimTK::Transform A, C;
    std::vector<int> slot;
};
bool map_custom_joint(const std::vector<FunctionSpec>& table, int nc, const std::vector<SimTK::Vec3>& axes,
                      const std::vector<int>& axis_fn, const std::vector<std::vector<int>>& args,
                      NativeJoint& out);

struct PathPoint {
    int mobod = 0;            // mobilized body index (0 = ground)
    int kind = 0;             // 0 fixed, 1 conditional, 2 moving
    SimTK::Vec3 location{0};  // fixed/conditional: in body; moving: default for axes w/o function
    int coord = -1;           // conditional: coordinate index
    double range_min = 0, range_max = 0;
    int fn[3] = {-1, -1, -1};     // moving: function ids per axis (-1: use location)
    int fcoord[3] = {-1, -1, -1}; // moving: coordinate per axis
    SimTK::Transform X_BF;    // moving: pose of the point's frame in the body
};

struct Coupler {
    int dependent = -1;
    int independent = -1;
    int fn = -1;
};

// ---- contact geometry and forces (contact_geometry.cpp, contact_force.cpp) ----
enum GeomKind : int { G_SPHERE = 0, G_HALFSPACE = 1, G_BOX = 2, G_CAPSULE = 3 };
struct ContactGeom {
    int kind = G_SPHERE;
    int mobod = 0;
    SimTK::Transform X_BG;      // geometry frame in its body
    double radius = 0;          // sphere, capsule
    double half_length = 0;     // capsule (along the geometry frame's y axis)
    SimTK::Vec3 half_dims{0};   // box
    double bounding_radius = 0; // set by add_contact_geometry (contact_broadphase.cpp)
};
// One point of contact between geometry a and geometry b, in ground.
struct ContactPoint {
    double depth = 0;          // penetration (> 0 when touching)
    SimTK::Vec3 normal{0};     // unit, from b towards a (pushes a away from b)
    SimTK::Vec3 point{0};      // midway between the two surfaces
    double radius = 0;         // Hertz effective radius of curvature
};
// Pose of a geometry in ground (precomputed per evaluation).
struct GeomPose {
    SimTK::Transform X;  // geometry frame in ground
};
// Up to 2 contact points (capsule lying on a plane: one per end); returns how many.
int collide(const ContactGeom& a, const GeomPose& pa, const ContactGeom& b, const GeomPose& pb,
            ContactPoint out[2]);
bool pair_supported(int kind_a, int kind_b);
// Broad phase (contact_broadphase.cpp): radius of the geometry's bounding sphere about its
// frame origin (infinite for a half-space); true when the two bounding spheres (or a
// bounding sphere and the half-space) are more than 1 nm apart, with gap = that lower bound
// of the separation and point = the midpoint between the two bounding surfaces.
double bounding_radius(const ContactGeom& g);
bool broadphase_separated(const ContactGeom& a, const GeomPose& pa, const ContactGeom& b, const GeomPose& pb,
                          double& gap, SimTK::Vec3& point);

enum ContactModel : int {
    CM_HYFYDY = 0,         // ContactForceSpec: (4/3) E sqrt(R) d^1.5 (1 + 1.5 c ddot)
    CM_HUNT_CROSSLEY = 1,  // OpenSim/Simbody HuntCrossleyForce
    CM_SMOOTH = 2,         // OpenSim/Simbody SmoothSphereHalfSpaceForce
};
struct ContactPair {
    int model = CM_HYFYDY;
    int a = -1, b = -1;    // geometry ids; force reported on a's body
    double stiffness = 0, dissipation = 0, us = 0, ud = 0, uv = 0, vt = 0.01;
    double cf = 1e-5, bd = 300, bv = 50;  // smooth model only
    bool enabled = true;
};
// Result of evaluating one contact pair.
struct PairResult {
    SimTK::Vec3 force{0};  // total force on a's body (normal + friction), ground
    // Application point, ground: touching: force-weighted mean of the contact points;
    // narrow-tested but not touching: the first contact point (midway between the closest
    // surface points); skipped by the broad phase: midway between the two bounding
    // spheres' surfaces (or the bounding sphere and the plane) along their normal.
    SimTK::Vec3 point{0};
    // Largest penetration; negative: separation (narrow phase: the signed distance's
    // negative; broad phase: minus the bounding-sphere gap, a lower bound of the separation,
    // so the true depth is <= this < 0); -1e300 for a disabled pair.
    double depth = 0;
    double bound = 0.05;   // smallest sphere/capsule radius of the pair (penetration scale)
};
// Per-body data an evaluation already has (Stepper::path_geometry), indexed by mobilized
// body: pose and spatial velocity [angular, origin linear] in ground, and constant mass data
// (for the implicit contact damping's effective mass).
struct BodyMass {
    double mass = 0;
    SimTK::Vec3 com{0};          // mass center in the body frame
    SimTK::Mat33 inv_inertia;    // inverse central inertia (body frame), if invertible
    bool invertible = false;
};
struct BodyKinematics {
    const SimTK::Transform* X = nullptr;
    const SimTK::SpatialVec* V = nullptr;
    const BodyMass* M = nullptr;
};

// ---- generalized forces (forces.cpp) ----
struct LimitForce {
    int coord = -1;
    double qup = 0, qlow = 0, Kup = 0, Klow = 0, damp = 0, w_trans = 0;  // SI units
    bool enabled = true;
};
double limit_force(const LimitForce& f, double q, double qdot);
struct Actuator {
    int coord = -1;
    double optimal_force = 1, min_control = -1e300, max_control = 1e300;
    bool enabled = true;
};

class System {
public:
    System();

    // ---- building (system_builder.cpp) ----
    void set_gravity(const SimTK::Vec3& g) { gravity_ = g; }
    int add_function(int kind, const std::vector<double>& params, int inner);
    // Returns the new mobilized body index.
    int add_body(const std::string& joint_type, int parent, double mass, const SimTK::Vec3& com,
                 const std::vector<double>& inertia6, const std::vector<double>& X_PF6,
                 const std::vector<double>& X_BM6, const std::vector<int>& coord_ids,
                 const std::vector<double>& axes18, const std::vector<int>& axis_fn,
                 const std::vector<std::vector<int>>& axis_args);
    void add_coupler(int dependent, int independent, int fn);
    int add_marker(int mobod, const SimTK::Vec3& location);
    // One muscle path; arrays have one entry per point.
    int add_path(const std::vector<PathPoint>& points);
    // Simulation-only elements (used by Stepper, not by the query methods):
    void add_lock(int coord);
    int add_limit_force(const LimitForce& f);
    int add_actuator(const Actuator& a);
    int add_contact_geometry(const ContactGeom& g);
    int add_contact_pair(const ContactPair& p);
    void set_path_enabled(int path, bool on);
    // Engine choices (before any add_body): CustomJoints whose functions are affine with
    // unit slope and whose axes are orthonormal become Pin/Slider/Gimbal/Bushing mobilizers
    // (joint_mapping.cpp); fully locked mobilizers are locked, not constrained.  Both on by
    // default; off gives OpenSim's construction (FunctionBased, ConstantSpeed) for testing.
    // contact_broadphase: skip the narrow phase of pairs whose bounding spheres keep apart
    // (contact_broadphase.cpp; forces unchanged, on by default).
    // direct_couplers: a Stepper solves the coordinate couplers' multipliers itself
    // (direct_couplers.cpp; same dynamics, on by default) instead of by Simbody's constraints.
    void set_engine_options(bool native_custom_joints, bool mobilizer_locks, bool contact_broadphase = true,
                            bool direct_couplers = true) {
        native_custom_ = native_custom_joints;
        mobilizer_locks_ = mobilizer_locks;
        contact_broadphase_ = contact_broadphase;
        direct_couplers_ = direct_couplers;
    }
    void finalize();

    // ---- sizes ----
    int n_coordinates() const { return static_cast<int>(coord_q_.size()); }
    int n_bodies() const { return matter_.getNumBodies(); }  // ground included
    int n_markers() const { return static_cast<int>(markers_.size()); }
    int n_paths() const { return static_cast<int>(path_start_.size()) - 1; }
    int nq() const { return work_.getNQ(); }
    const std::vector<int>& coordinate_q_index() const { return coord_q_; }
    const std::vector<int>& coordinate_u_index() const { return coord_u_; }
    const std::vector<std::string>& mobilizer_types() const { return mobilizer_types_; }
    double total_mass() const;
    int n_limit_forces() const { return static_cast<int>(limits_.size()); }
    int n_actuators() const { return static_cast<int>(actuators_.size()); }
    int n_contact_geometry() const { return static_cast<int>(geoms_.size()); }
    int n_contacts() const { return static_cast<int>(pairs_.size()); }

    // ---- state loading (all queries start here) ----
    void load(const double* q, const double* u, double t);
    void satisfy_couplers(double* q, double* u) const;

    // ---- kinematics (kinematics.cpp) ----
    void center_of_mass(const double* q, double* out3);
    void center_of_mass_velocity(const double* q, const double* u, double* out3);
    void station_positions(const double* q, const int* bodies, const double* pts, int k, double* out);
    void station_velocities(const double* q, const double* u, const int* bodies, const double* pts,
                            int k, double* out);
    void marker_positions(const double* q, double* out);
    // d(marker)/dq (3 n_markers, n_coordinates); chain_couplers: along the couplers
    void marker_jacobian(const double* q, double* out, bool chain_couplers);
    void body_transforms(const double* q, double* out);  // (n_bodies, 12): R row-major, p

    // ---- dynamics (dynamics.cpp) ----
    void mass_matrix(const double* q, double* out);
    void forward_dynamics(const double* q, const double* u, double t, const double* tau, double* udot);
    void inverse_dynamics(const double* q, const double* u, double t, const double* udot,
                          const double* tau_applied, double* tau);
    // (n_bodies-1, 6) reaction on each body at its mobilizer M origin, in ground.
    void reaction_forces(const double* q, const double* u, double t, const double* udot, double* out);

    // ---- paths (paths.cpp) ----
    void path_lengths(const double* q, double* out);
    void lengthening_speeds(const double* q, const double* u, double* out);
    void moment_arms(const double* q, double* out);  // (n_paths, n_coordinates)

    friend class Stepper;
    friend double simbody_seconds_per_step(System&, const double*, const double*, double, int, bool, int);
    // Contact pair `k` on state `s` (realized to Velocity); adds its body forces to F.
    // dt > 0: the step the force is for; the damping of CM_HYFYDY pairs is then linearly
    // implicit over that step (see contact_force.cpp); dt = 0: explicit.
    // Body poses/velocities come from bk (no Simbody query per contact).
    void eval_contact(const BodyKinematics& bk, int k, const std::vector<GeomPose>& poses,
                      SimTK::Vector_<SimTK::SpatialVec>& F, PairResult& r, double dt = 0) const;
    void geom_poses(const SimTK::Transform* X_GB, std::vector<GeomPose>& poses) const;
    void body_mass_data(const SimTK::State& s, std::vector<BodyMass>& out) const;  // Instance stage

private:
    void require_finalized() const;
    void gravity_body_forces(SimTK::Vector_<SimTK::SpatialVec>& F) const;
    void udot_coord_to_system(const double* udot, SimTK::Vector& out) const;
    // Newton-Euler joint loads (reactions.cpp) on a state realized to Velocity; F_app: body
    // forces applied besides gravity (about body origins, ground), or nullptr.
    void newton_euler_reactions(const SimTK::State& s, const SimTK::Vector& udot_sys,
                                const SimTK::Vector_<SimTK::SpatialVec>* F_app, double* out) const;
    // paths (paths.cpp), on any realized state of this system
    void eval_path_lengths(const SimTK::State& s, double* out) const;
    void eval_path_speeds(const SimTK::State& s, double* out) const;
    SimTK::Vec3 point_location_in_body(const SimTK::State& s, const PathPoint& p) const;
    SimTK::Vec3 point_velocity_in_body(const SimTK::State& s, const PathPoint& p) const;
    // d(location component a)/dq of a MovingPathPoint (at the unclamped coordinate, as OpenSim)
    double moving_point_rate(const SimTK::State& s, const PathPoint& p, int a,
                             const ScalarFunction& f) const;
    bool point_active(const SimTK::State& s, const PathPoint& p) const;

    SimTK::MultibodySystem system_;
    SimTK::SimbodyMatterSubsystem matter_;
    SimTK::GeneralForceSubsystem forces_;
    SimTK::Force::DiscreteForces discrete_;
    SimTK::Vec3 gravity_{0, -9.80665, 0};
    std::vector<FunctionSpec> functions_;
    struct CoordSlot { int mobod; int which; };
    std::vector<CoordSlot> coord_slot_;       // per coordinate: mobilizer and its q index
    std::vector<int> coord_q_, coord_u_;      // per coordinate: system q / u index
    std::vector<Coupler> couplers_;
    std::vector<std::pair<int, SimTK::Vec3>> markers_;
    std::vector<PathPoint> points_;
    std::vector<int> path_start_{0};
    std::vector<std::unique_ptr<ScalarFunction>> point_fns_;  // 3 per point (nullptr if none)
    std::vector<std::unique_ptr<ScalarFunction>> coupler_fns_;  // one per coupler
    std::vector<char> path_enabled_;
    std::vector<int> locks_;                          // locked coordinates
    std::vector<SimTK::ConstraintIndex> lock_constraints_;  // disabled by default
    // per coupler: its Simbody constraint (used by the System's own dynamics) and whether a
    // Stepper solves it itself (direct_couplers.cpp; all or none: only when the couplers are
    // the only constraints and touch no locked coordinate)
    std::vector<SimTK::ConstraintIndex> coupler_constraints_;
    std::vector<char> coupler_direct_;
    std::vector<std::string> mobilizer_types_{"Ground"};  // per mobilized body
    std::vector<int> locked_mobods_;                  // mobilizers locked as a whole
    bool native_custom_ = true, mobilizer_locks_ = true, contact_broadphase_ = true, direct_couplers_ = true;
    void apply_locks(SimTK::State& s) const;          // in a Stepper's state (Model stage)
    std::vector<LimitForce> limits_;
    std::vector<Actuator> actuators_;
    std::vector<ContactGeom> geoms_;
    std::vector<ContactPair> pairs_;
    bool finalized_ = false;
    SimTK::State work_;
};

double simbody_seconds_per_step(System& sys, const double* q, const double* u, double dt, int n,
                                bool with_locks, int mode);

enum StepStatus : int { STEP_OK = 0, STEP_NAN = 1, STEP_BLOWUP = 2 };

// Buffers a Stepper reads and writes (all owned by the caller, C-contiguous float64).
struct StepperBuffers {
    double* q = nullptr;          // (n_coordinates,) state, read and written
    double* u = nullptr;          // (n_coordinates,)
    const double* tension = nullptr;   // (n_paths,)
    const double* control = nullptr;   // (n_actuators,)
    const double* genforce = nullptr;  // (n_coordinates,)
    double* path_length = nullptr;     // (n_paths,)
    double* path_speed = nullptr;      // (n_paths,)
    double* contact_force = nullptr;   // (n_contacts, 3)
    double* contact_point = nullptr;   // (n_contacts, 3)
    double* limit_force = nullptr;     // (n_limit_forces,)
};

// Fixed-step semi-explicit Euler on its own Simbody State (integrator.cpp):
//   udot = f(t, q, u; forces);  u += h udot;  q += h N(q) u;  t += h.
// Couplers: the dependent coordinate is prescribed from its independent one after each
// update (q_dep = f(q_ind), u_dep = f'(q_ind) u_ind); locked coordinates: u = 0 constraints
// (enabled in this state only), q held at its value at construction.
class Stepper {
public:
    Stepper(System& sys, double dt, const StepperBuffers& buf, double t0, double max_speed,
            double max_penetration, double penetration_fraction, std::vector<std::string> coordinate_names,
            std::vector<std::string> contact_names);
    int step(double t_in);       // one step; returns StepStatus
    int step_n(int n, double t_in);
    double time() const { return s_.getTime(); }
    double dt() const { return h_; }
    int n_bodies() const { return nb_; }  // ground included
    const std::string& message() const { return msg_; }
    // Evaluate the outputs for the buffers' current q, u (also done automatically when the
    // caller changed q/u since the last step).
    void refresh(double t_in);
    // Joint reaction loads at the current state under every force the next step applies
    // (reactions.cpp): out (n_bodies-1, 6) per mobilized body [moment, force] at its M
    // origin, in ground.  Realizes Acceleration on the stepper's state; NaNs and a non-OK
    // status when the state or an input is not finite.
    int joint_reactions(double t_in, double* out);

private:
    bool sync(double t_in);        // load q/u from buffers if they changed; true if reloaded
    void load_buffers(double t_in);
    // the dependent coordinates of every coupler from its independent one: q = f(x),
    // u = f'(x)·u_x (Q, U: the state's vectors, taken with updQ/updU by the caller)
    void enforce_couplers(SimTK::Vector& Q, SimTK::Vector& U) const;
    int evaluate_current();        // realize Velocity, outputs, state-dependent forces; status
    // realize Acceleration -> udot_, with the direct couplers' multipliers (direct_couplers.cpp)
    void realize_udot();
    void write_buffers();
    int assemble_forces();         // step inputs + state-dependent forces -> DiscreteForces
    void path_geometry();          // unit-tension forces of every path at the current state
    void clear_outputs_nonfinite();

    System& sys_;
    double h_;
    StepperBuffers b_;
    double max_speed_, max_pen_, pen_frac_;
    SimTK::State s_;
    int n_, nb_;
    std::vector<double> q_cache_, u_cache_;   // last values written to / read from buffers
    std::vector<double> q_lock_;              // per lock: held q
    SimTK::Vector udot_, qdot_, Ubak_, Qbak_, mob_;
    SimTK::Vector_<SimTK::SpatialVec> F_state_, F_;
    SimTK::Vector mob_state_;
    // couplers solved here (ids into System::couplers_): their constraints are disabled in s_
    std::vector<int> direct_;
    SimTK::Vector g_;                          // scratch: one coupler's constraint row G_j^T
    std::vector<SimTK::Vector> R_;             // per direct coupler: M^-1 G_j^T
    std::vector<double> A_, rhs_, d1_;         // the multipliers' system
    // per path: unit-tension spatial forces per body (entries [start, end))
    std::vector<int> pf_start_, pf_body_;
    std::vector<SimTK::SpatialVec> pf_force_;
    std::vector<int> pm_start_, pm_u_;        // moving-point mobility forces per unit tension
    std::vector<double> pm_coef_;
    std::vector<GeomPose> poses_;
    std::vector<SimTK::Transform> X_GB_;      // per body, filled by path_geometry
    std::vector<SimTK::SpatialVec> V_GB_;
    std::vector<BodyMass> M_GB_;              // per body, constant (constructor)
    std::string msg_;
    double t_bak_ = 0;
    double t_cache_ = 0;
    int status_ = STEP_OK;  // status of the current state's evaluation
    std::vector<std::string> coord_names_, contact_names_;
};

}  // namespace stsbio
