// Building the Simbody system: bodies, mobilizers (one per OpenSim joint), coordinate
// couplers, markers, and the coordinate -> (q, u) slot maps.
//
// Joint mapping (as OpenSim 4.6 does it):
//   CustomJoint   -> MobilizedBody::FunctionBased(nmobilities = #coordinates, 6 functions,
//                    per-axis argument indices, 6 axes as given), or the native mobilizer
//                    that moves the body identically when there is one (joint_mapping.cpp)
//   PinJoint -> Pin, SliderJoint -> Slider, WeldJoint -> Weld, UniversalJoint -> Universal,
//   BallJoint -> Ball, FreeJoint -> Free, PlanarJoint -> Planar, GimbalJoint -> Gimbal.
// Coordinate j of a joint is the mobilizer's q/u number j (a permutation for native
// mobilizers standing in for CustomJoints).  Ball and Free use Euler angles
// (body-fixed X-Y-Z), as OpenSim sets `setUseEulerAngles(state, true)`.
#include "shim.hpp"

#include <algorithm>
#include <cmath>

namespace stsbio {
namespace {

SimTK::Transform transform_from6(const std::vector<double>& v, const char* what) {
    if (v.size() != 6) throw std::invalid_argument(std::string(what) + ": expected 6 numbers");
    SimTK::Rotation R(SimTK::BodyRotationSequence, v[3], SimTK::XAxis, v[4], SimTK::YAxis, v[5],
                      SimTK::ZAxis);
    return SimTK::Transform(R, SimTK::Vec3(v[0], v[1], v[2]));
}

// OpenSim gives the inertia about the mass center; Simbody wants it about the body origin.
// Built without Simbody's validity checks: OpenSim (a Release build) accepts inertias that
// violate the triangle inequality (LaiArnold's toes), and so must we; the Debian library's
// Inertia constructors would throw on them (they check whenever NDEBUG is undefined).
SimTK::MassProperties mass_properties(double m, const SimTK::Vec3& c, const std::vector<double>& I6) {
    SimTK::MassProperties mp;
    if (m == 0) {
        mp.setMassProperties(0.0, c, SimTK::UnitInertia(0.0));
        return mp;
    }
    SimTK::SymMat33 I(0.0);
    I.updDiag() = SimTK::Vec3(I6[0], I6[1], I6[2]);
    I.updLower() = SimTK::Vec3(I6[3], I6[4], I6[5]);  // xy, xz, yz
    if (c.norm() > SimTK::Eps) {  // parallel-axis shift from the mass center to the origin
        const double cc = dot(c, c);
        I.updDiag() += m * SimTK::Vec3(cc - c[0] * c[0], cc - c[1] * c[1], cc - c[2] * c[2]);
        I.updLower() -= m * SimTK::Vec3(c[0] * c[1], c[0] * c[2], c[1] * c[2]);
    }
    SimTK::UnitInertia G(1.0);
    const_cast<SimTK::SymMat33&>(G.asSymMat33()) = I / m;
    mp.setMassProperties(m, c, G);
    return mp;
}

}  // namespace

System::System()
    : matter_(system_), forces_(system_), discrete_(forces_, matter_) {}

void System::require_finalized() const {
    if (!finalized_) throw std::logic_error("stsbio shim: System used before finalize()");
}

int System::add_function(int kind, const std::vector<double>& params, int inner) {
    if (finalized_) throw std::logic_error("add_function after finalize");
    functions_.push_back(FunctionSpec{kind, params, inner});
    const int id = static_cast<int>(functions_.size()) - 1;
    make_scalar_function(functions_, id);  // validates now, not at first use
    return id;
}

int System::add_body(const std::string& type, int parent, double mass, const SimTK::Vec3& com,
                     const std::vector<double>& I6, const std::vector<double>& X_PF6,
                     const std::vector<double>& X_BM6, const std::vector<int>& coord_ids,
                     const std::vector<double>& axes18, const std::vector<int>& axis_fn,
                     const std::vector<std::vector<int>>& axis_args) {
    if (finalized_) throw std::logic_error("add_body after finalize");
    if (parent < 0 || parent >= matter_.getNumBodies())
        throw std::invalid_argument("add_body: parent body index out of range");
    if (I6.size() != 6) throw std::invalid_argument("add_body: inertia needs 6 numbers");
    if (!(mass >= 0)) throw std::invalid_argument("add_body: mass must be >= 0");
    SimTK::Body::Rigid body(mass_properties(mass, com, I6));
    const SimTK::Transform X_PF = transform_from6(X_PF6, "parent offset");
    const SimTK::Transform X_BM = transform_from6(X_BM6, "child offset");
    SimTK::MobilizedBody& P = matter_.updMobilizedBody(SimTK::MobilizedBodyIndex(parent));
    const int nc = static_cast<int>(coord_ids.size());
    auto expect = [&](int n) {
        if (nc != n)
            throw std::invalid_argument(type + " needs " + std::to_string(n) + " coordinates, got " +
                                        std::to_string(nc));
    };
    SimTK::MobilizedBodyIndex idx;
    std::string mobilizer_type = type.substr(0, type.size() - 5);  // "PinJoint" -> "Pin"
    std::vector<int> slot(nc);  // mobilizer q/u number of the joint's coordinate j
    for (int j = 0; j < nc; ++j) slot[j] = j;
    if (type == "CustomJoint") {
        if (nc < 1 || nc > 6) throw std::invalid_argument("CustomJoint needs 1 to 6 coordinates");
        if (axes18.size() != 18 || axis_fn.size() != 6 || axis_args.size() != 6)
            throw std::invalid_argument("CustomJoint needs 6 axes, 6 functions, 6 argument lists");
        std::vector<const SimTK::Function*> fns(6);
        std::vector<std::vector<int>> args(6);
        std::vector<SimTK::Vec3> axes(6);
        for (int i = 0; i < 6; ++i) {
            for (int a : axis_args[i])
                if (a < 0 || a >= nc) throw std::invalid_argument("CustomJoint axis argument out of range");
            if (axis_args[i].size() > 1)
                throw std::invalid_argument("CustomJoint: multi-coordinate axis functions unsupported");
            args[i] = axis_args[i];
            axes[i] = SimTK::Vec3(axes18[3 * i], axes18[3 * i + 1], axes18[3 * i + 2]);
        }
        NativeJoint nj;
        if (native_custom_ && map_custom_joint(functions_, nc, axes, axis_fn, args, nj)) {
            const SimTK::Transform F = X_PF * nj.A, M = X_BM * ~nj.C;
            switch (nj.type) {
            case NativeJoint::PIN: idx = SimTK::MobilizedBody::Pin(P, F, body, M).getMobilizedBodyIndex(); break;
            case NativeJoint::SLIDER: idx = SimTK::MobilizedBody::Slider(P, F, body, M).getMobilizedBodyIndex(); break;
            case NativeJoint::PLANAR: idx = SimTK::MobilizedBody::Planar(P, F, body, M).getMobilizedBodyIndex(); break;
            case NativeJoint::GIMBAL: idx = SimTK::MobilizedBody::Gimbal(P, F, body, M).getMobilizedBodyIndex(); break;
            case NativeJoint::BUSHING: idx = SimTK::MobilizedBody::Bushing(P, F, body, M).getMobilizedBodyIndex(); break;
            }
            slot = nj.slot;
            static const char* names[] = {"Pin", "Slider", "Planar", "Gimbal", "Bushing"};
            mobilizer_type = names[nj.type];
        } else {
            mobilizer_type = "FunctionBased";
            for (int i = 0; i < 6; ++i)
                fns[i] = make_simtk_function(functions_, axis_fn[i], static_cast<int>(args[i].size()));
            SimTK::MobilizedBody::FunctionBased m(P, X_PF, body, X_BM, nc, fns, args, axes);
            idx = m.getMobilizedBodyIndex();
        }
    } else if (type == "PinJoint") {
        expect(1); idx = SimTK::MobilizedBody::Pin(P, X_PF, body, X_BM).getMobilizedBodyIndex();
    } else if (type == "SliderJoint") {
        expect(1); idx = SimTK::MobilizedBody::Slider(P, X_PF, body, X_BM).getMobilizedBodyIndex();
    } else if (type == "WeldJoint") {
        expect(0); idx = SimTK::MobilizedBody::Weld(P, X_PF, body, X_BM).getMobilizedBodyIndex();
    } else if (type == "UniversalJoint") {
        expect(2); idx = SimTK::MobilizedBody::Universal(P, X_PF, body, X_BM).getMobilizedBodyIndex();
    } else if (type == "BallJoint") {
        expect(3); idx = SimTK::MobilizedBody::Ball(P, X_PF, body, X_BM).getMobilizedBodyIndex();
    } else if (type == "FreeJoint") {
        expect(6); idx = SimTK::MobilizedBody::Free(P, X_PF, body, X_BM).getMobilizedBodyIndex();
    } else if (type == "PlanarJoint") {
        expect(3); idx = SimTK::MobilizedBody::Planar(P, X_PF, body, X_BM).getMobilizedBodyIndex();
    } else if (type == "GimbalJoint") {
        expect(3); idx = SimTK::MobilizedBody::Gimbal(P, X_PF, body, X_BM).getMobilizedBodyIndex();
    } else {
        throw std::invalid_argument("unsupported joint type: " + type);
    }
    mobilizer_types_.resize(static_cast<int>(idx) + 1);
    mobilizer_types_[idx] = mobilizer_type;
    for (int j = 0; j < nc; ++j) {
        const int c = coord_ids[j];
        if (c < 0) throw std::invalid_argument("negative coordinate id");
        if (c >= static_cast<int>(coord_slot_.size())) coord_slot_.resize(c + 1, CoordSlot{-1, -1});
        if (coord_slot_[c].mobod >= 0) throw std::invalid_argument("coordinate id used twice");
        coord_slot_[c] = CoordSlot{static_cast<int>(idx), slot[j]};
    }
    return static_cast<int>(idx);
}

void System::add_coupler(int dependent, int independent, int fn) {
    if (finalized_) throw std::logic_error("add_coupler after finalize");
    const int n = static_cast<int>(coord_slot_.size());
    if (dependent < 0 || dependent >= n || independent < 0 || independent >= n || dependent == independent)
        throw std::invalid_argument("add_coupler: coordinate ids out of range");
    make_scalar_function(functions_, fn);
    couplers_.push_back(Coupler{dependent, independent, fn});
}

int System::add_marker(int mobod, const SimTK::Vec3& location) {
    if (mobod < 0 || mobod >= matter_.getNumBodies())
        throw std::invalid_argument("add_marker: body index out of range");
    markers_.emplace_back(mobod, location);
    return static_cast<int>(markers_.size()) - 1;
}

int System::add_path(const std::vector<PathPoint>& pts) {
    const int nb = matter_.getNumBodies();
    const int nc = static_cast<int>(coord_slot_.size());
    for (const PathPoint& p : pts) {
        if (p.mobod < 0 || p.mobod >= nb) throw std::invalid_argument("path point body out of range");
        if (p.kind == 1 && (p.coord < 0 || p.coord >= nc))
            throw std::invalid_argument("conditional path point coordinate out of range");
        if (p.kind < 0 || p.kind > 2) throw std::invalid_argument("path point kind invalid");
        for (int a = 0; a < 3; ++a) {
            if (p.kind == 2 && p.fn[a] >= 0) {
                if (p.fcoord[a] < 0 || p.fcoord[a] >= nc)
                    throw std::invalid_argument("moving path point coordinate out of range");
                point_fns_.push_back(make_scalar_function(functions_, p.fn[a]));
            } else {
                point_fns_.push_back(nullptr);
            }
        }
        points_.push_back(p);
    }
    path_start_.push_back(static_cast<int>(points_.size()));
    return n_paths() - 1;
}

void System::add_lock(int coord) {
    if (finalized_) throw std::logic_error("add_lock after finalize");
    if (coord < 0 || coord >= static_cast<int>(coord_slot_.size()))
        throw std::invalid_argument("add_lock: coordinate id out of range");
    for (int c : locks_)
        if (c == coord) return;
    locks_.push_back(coord);
}

int System::add_limit_force(const LimitForce& f) {
    if (finalized_) throw std::logic_error("add_limit_force after finalize");
    if (f.coord < 0 || f.coord >= static_cast<int>(coord_slot_.size()))
        throw std::invalid_argument("add_limit_force: coordinate id out of range");
    limits_.push_back(f);
    return n_limit_forces() - 1;
}

int System::add_actuator(const Actuator& a) {
    if (finalized_) throw std::logic_error("add_actuator after finalize");
    if (a.coord < 0 || a.coord >= static_cast<int>(coord_slot_.size()))
        throw std::invalid_argument("add_actuator: coordinate id out of range");
    actuators_.push_back(a);
    return n_actuators() - 1;
}

int System::add_contact_geometry(const ContactGeom& g) {
    if (finalized_) throw std::logic_error("add_contact_geometry after finalize");
    if (g.mobod < 0 || g.mobod >= matter_.getNumBodies())
        throw std::invalid_argument("add_contact_geometry: body index out of range");
    if (g.kind < G_SPHERE || g.kind > G_CAPSULE) throw std::invalid_argument("unknown contact geometry kind");
    if ((g.kind == G_SPHERE || g.kind == G_CAPSULE) && !(g.radius > 0))
        throw std::invalid_argument("contact sphere/capsule radius must be > 0");
    if (g.kind == G_CAPSULE && !(g.half_length >= 0))
        throw std::invalid_argument("contact capsule half_length must be >= 0");
    if (g.kind == G_BOX && !(g.half_dims[0] > 0 && g.half_dims[1] > 0 && g.half_dims[2] > 0))
        throw std::invalid_argument("contact box half dimensions must be > 0");
    geoms_.push_back(g);
    geoms_.back().bounding_radius = bounding_radius(g);
    return n_contact_geometry() - 1;
}

int System::add_contact_pair(const ContactPair& p) {
    if (finalized_) throw std::logic_error("add_contact_pair after finalize");
    const int ng = n_contact_geometry();
    if (p.a < 0 || p.a >= ng || p.b < 0 || p.b >= ng || p.a == p.b)
        throw std::invalid_argument("add_contact_pair: geometry ids out of range");
    const int ka = geoms_[p.a].kind, kb = geoms_[p.b].kind;
    if (p.model == CM_SMOOTH && !(ka == G_SPHERE && kb == G_HALFSPACE))
        throw std::invalid_argument("SmoothSphereHalfSpaceForce needs a sphere and a half-space");
    if (!pair_supported(ka, kb))
        throw std::invalid_argument("unsupported contact geometry pairing");
    if (p.model < CM_HYFYDY || p.model > CM_SMOOTH) throw std::invalid_argument("unknown contact model");
    pairs_.push_back(p);
    return n_contacts() - 1;
}

void System::set_path_enabled(int path, bool on) {
    if (path < 0 || path >= n_paths()) throw std::invalid_argument("set_path_enabled: path out of range");
    path_enabled_.resize(n_paths(), 1);
    path_enabled_[path] = on ? 1 : 0;
}

void System::finalize() {
    if (finalized_) return;
    for (size_t c = 0; c < coord_slot_.size(); ++c)
        if (coord_slot_[c].mobod < 0) throw std::invalid_argument("coordinate id without a joint");
    path_enabled_.resize(n_paths(), 1);
    for (const Coupler& k : couplers_) coupler_fns_.push_back(make_scalar_function(functions_, k.fn));
    SimTK::Force::UniformGravity(forces_, matter_, gravity_);
    // Locked coordinates (used by a Stepper only; stsbio's kinematic and dynamic queries
    // ignore locks).  A mobilizer whose coordinates are all locked is locked as a whole
    // (MobilizedBody::lockAt at velocity level, u = 0: prescribed motion, no constraint
    // equation: Simbody removes it from the dynamics instead of adding a multiplier);
    // other locked coordinates get a u = 0 ConstantSpeed constraint, disabled by default.
    // Both give the same udot of the free coordinates (same constrained dynamics).
    for (int c : locks_) {
        const int mob = coord_slot_[c].mobod;
        int n_mob = 0, n_locked = 0;
        for (size_t k = 0; k < coord_slot_.size(); ++k) {
            if (coord_slot_[k].mobod != mob) continue;
            ++n_mob;
            for (int l : locks_) n_locked += (l == static_cast<int>(k));
        }
        if (mobilizer_locks_ && n_mob == n_locked) {
            if (std::find(locked_mobods_.begin(), locked_mobods_.end(), mob) == locked_mobods_.end())
                locked_mobods_.push_back(mob);
            continue;
        }
        SimTK::MobilizedBody& mb = matter_.updMobilizedBody(SimTK::MobilizedBodyIndex(mob));
        SimTK::Constraint::ConstantSpeed cs(mb, SimTK::MobilizerUIndex(coord_slot_[c].which), 0.0);
        cs.setDisabledByDefault(true);
        lock_constraints_.push_back(cs.getConstraintIndex());
    }
    for (const Coupler& k : couplers_) {
        std::vector<SimTK::MobilizedBodyIndex> bodies{
            SimTK::MobilizedBodyIndex(coord_slot_[k.independent].mobod),
            SimTK::MobilizedBodyIndex(coord_slot_[k.dependent].mobod)};
        std::vector<SimTK::MobilizerQIndex> qs{SimTK::MobilizerQIndex(coord_slot_[k.independent].which),
                                               SimTK::MobilizerQIndex(coord_slot_[k.dependent].which)};
        SimTK::Constraint::CoordinateCoupler cc(matter_, make_coupler_function(functions_, k.fn), bodies, qs);
        coupler_constraints_.push_back(cc.getConstraintIndex());
    }
    // The Stepper's multipliers (direct_couplers.cpp) use M^-1, which respects locked
    // mobilizers but not other constraints: solve the couplers there only when they are the
    // system's only constraints and none touches a locked coordinate.
    bool direct = direct_couplers_ && lock_constraints_.empty();
    for (const Coupler& k : couplers_)
        direct = direct && std::find(locks_.begin(), locks_.end(), k.dependent) == locks_.end() &&
                 std::find(locks_.begin(), locks_.end(), k.independent) == locks_.end();
    coupler_direct_.assign(couplers_.size(), direct);
    system_.realizeTopology();
    work_ = system_.getDefaultState();
    matter_.setUseEulerAngles(work_, true);
    system_.realizeModel(work_);
    const int n = static_cast<int>(coord_slot_.size());
    if (n != work_.getNU())
        throw std::logic_error("coordinate count " + std::to_string(n) + " != nu " +
                               std::to_string(work_.getNU()));
    coord_q_.resize(n);
    coord_u_.resize(n);
    for (int c = 0; c < n; ++c) {
        const SimTK::MobilizedBody& m = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(coord_slot_[c].mobod));
        coord_q_[c] = m.getFirstQIndex(work_) + coord_slot_[c].which;
        coord_u_[c] = m.getFirstUIndex(work_) + coord_slot_[c].which;
    }
    system_.realize(work_, SimTK::Stage::Instance);
    finalized_ = true;
}

void System::apply_locks(SimTK::State& s) const {
    // s realized to Model; leaves it at Model stage (locks are Instance-stage changes)
    for (SimTK::ConstraintIndex ci : lock_constraints_) matter_.getConstraint(ci).enable(s);
    for (int mob : locked_mobods_) {
        const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(mob));
        mb.lockAt(s, SimTK::Vector(mb.getNumU(s), 0.0), SimTK::Motion::Velocity);
    }
}

double System::total_mass() const {
    require_finalized();
    double m = 0;
    for (int b = 1; b < matter_.getNumBodies(); ++b)
        m += matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(b)).getBodyMass(work_);
    return m;
}

void System::load(const double* q, const double* u, double t) {
    require_finalized();
    const int n = n_coordinates();
    if (q) {
        SimTK::Vector& Q = work_.updQ();
        for (int c = 0; c < n; ++c) Q[coord_q_[c]] = q[c];
    }
    if (u) {
        SimTK::Vector& U = work_.updU();
        for (int c = 0; c < n; ++c) U[coord_u_[c]] = u[c];
    }
    work_.setTime(t);
}

void System::satisfy_couplers(double* q, double* u) const {
    require_finalized();
    // dependent = f(independent); repeat so that chains of couplers settle.
    for (size_t pass = 0; pass <= couplers_.size(); ++pass) {
        for (size_t i = 0; i < couplers_.size(); ++i) {
            const Coupler& k = couplers_[i];
            const ScalarFunction* f = coupler_fns_[i].get();
            const double x = q[k.independent];
            q[k.dependent] = f->value(x);
            if (u) u[k.dependent] = f->deriv(x, 1) * u[k.independent];
        }
    }
}

}  // namespace stsbio
