// Fixed-step semi-explicit Euler (Stepper), one call per step, no allocation per step.
//
// Per step, from a state whose Velocity stage and state-dependent forces (contacts, limit
// forces, unit-tension path geometry) were evaluated at the end of the previous step:
//   1. body forces = contacts + sum_m T_m * (unit-tension path forces of m); mobility forces
//      = limit forces + actuators (clamped control * optimal force) + caller's generalized
//      forces + moving-path-point terms; stored in the state's DiscreteForces;
//   2. realize Acceleration (gravity, locks) -> udot, plus the couplers' multipliers
//      (direct_couplers.cpp);
//   3. u += h udot; q += h N(q) u (multiplyByN at the old q: Euler-angle rates for Ball/Free);
//      locked: u = 0, q held; coupled: q_dep = f(q_ind), u_dep = f'(q_ind) u_ind;
//   4. t += h; check q, u finite (else NAN) and |u| <= max_speed (else BLOWUP);
//   5. realize Velocity and evaluate the outputs and the state-dependent forces for the next
//      step; a contact penetrating deeper than min(fraction*radius, max_penetration) is a
//      BLOWUP (radius: the pair's smallest sphere/capsule radius).
// On a failed step the previous state is restored (and re-evaluated).
#include "shim.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <chrono>
#include <sstream>

namespace stsbio {

Stepper::Stepper(System& sys, double dt, const StepperBuffers& buf, double t0, double max_speed,
                 double max_penetration, double penetration_fraction,
                 std::vector<std::string> coordinate_names, std::vector<std::string> contact_names)
    : sys_(sys), h_(dt), b_(buf), max_speed_(max_speed), max_pen_(max_penetration), pen_frac_(penetration_fraction),
      coord_names_(std::move(coordinate_names)), contact_names_(std::move(contact_names)) {
    sys_.require_finalized();
    if (!(dt > 0) || !std::isfinite(dt)) throw std::invalid_argument("Stepper: dt must be > 0");
    n_ = sys_.n_coordinates();
    nb_ = sys_.matter_.getNumBodies();
    s_ = sys_.system_.getDefaultState();
    sys_.matter_.setUseEulerAngles(s_, true);
    sys_.system_.realizeModel(s_);
    sys_.apply_locks(s_);
    for (size_t i = 0; i < sys_.couplers_.size(); ++i) {
        if (!sys_.coupler_direct_[i]) continue;
        sys_.matter_.getConstraint(sys_.coupler_constraints_[i]).disable(s_);
        direct_.push_back(static_cast<int>(i));
    }
    sys_.system_.realize(s_, SimTK::Stage::Instance);
    const int nu = s_.getNU(), nq = s_.getNQ();
    g_.resize(nu);
    R_.assign(direct_.size(), SimTK::Vector(nu, 0.0));
    A_.assign(direct_.size() * direct_.size(), 0.0);
    rhs_.assign(direct_.size(), 0.0);
    d1_.assign(direct_.size(), 0.0);
    udot_.resize(nu); qdot_.resize(nq); Ubak_.resize(nu); Qbak_.resize(nq);
    mob_.resize(nu); mob_state_.resize(nu);
    F_.resize(nb_); F_state_.resize(nb_);
    mob_ = 0; mob_state_ = 0;
    F_ = SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0));
    F_state_ = F_;
    sys_.discrete_.setAllBodyForces(s_, F_);
    sys_.discrete_.setAllMobilityForces(s_, mob_);
    const int np = sys_.n_paths();
    pf_start_.assign(np + 1, 0);
    pm_start_.assign(np + 1, 0);
    pf_body_.reserve(sys_.points_.size() + 1);
    pf_force_.reserve(sys_.points_.size() + 1);
    pm_u_.reserve(3 * sys_.points_.size() + 1);
    pm_coef_.reserve(3 * sys_.points_.size() + 1);
    poses_.resize(sys_.geoms_.size());
    X_GB_.resize(nb_);
    V_GB_.resize(nb_);
    sys_.body_mass_data(s_, M_GB_);
    q_cache_.assign(n_, 0.0);
    u_cache_.assign(n_, 0.0);
    q_lock_.assign(sys_.locks_.size(), 0.0);
    load_buffers(t0);
    status_ = evaluate_current();
    write_buffers();
}

void Stepper::load_buffers(double t_in) {
    SimTK::Vector& Q = s_.updQ();
    SimTK::Vector& U = s_.updU();
    for (int c = 0; c < n_; ++c) {
        Q[sys_.coord_q_[c]] = b_.q[c];
        U[sys_.coord_u_[c]] = b_.u[c];
    }
    for (size_t i = 0; i < sys_.locks_.size(); ++i) {
        const int c = sys_.locks_[i];
        q_lock_[i] = b_.q[c];
        U[sys_.coord_u_[c]] = 0;
    }
    enforce_couplers(Q, U);
    s_.setTime(t_in);
}

void Stepper::enforce_couplers(SimTK::Vector& Q, SimTK::Vector& U) const {
    for (size_t i = 0; i < sys_.couplers_.size(); ++i) {
        const Coupler& k = sys_.couplers_[i];
        const ScalarFunction* f = sys_.coupler_fns_[i].get();
        const double x = Q[sys_.coord_q_[k.independent]];
        Q[sys_.coord_q_[k.dependent]] = f->value(x);
        U[sys_.coord_u_[k.dependent]] = f->deriv(x, 1) * U[sys_.coord_u_[k.independent]];
    }
}

void Stepper::write_buffers() {
    const SimTK::Vector& Q = s_.getQ();
    const SimTK::Vector& U = s_.getU();
    for (int c = 0; c < n_; ++c) {
        q_cache_[c] = b_.q[c] = Q[sys_.coord_q_[c]];
        u_cache_[c] = b_.u[c] = U[sys_.coord_u_[c]];
    }
    t_cache_ = s_.getTime();
}

bool Stepper::sync(double t_in) {
    if (std::memcmp(q_cache_.data(), b_.q, n_ * sizeof(double)) != 0 ||
        std::memcmp(u_cache_.data(), b_.u, n_ * sizeof(double)) != 0) {
        load_buffers(t_in);
        status_ = evaluate_current();
        write_buffers();
        return true;
    }
    if (t_in != t_cache_) {
        s_.setTime(t_in);
        t_cache_ = t_in;
    }
    return false;
}

void Stepper::refresh(double t_in) {
    load_buffers(t_in);
    status_ = evaluate_current();
    write_buffers();
}

int Stepper::evaluate_current() {
    const SimTK::Vector& Q = s_.getQ();
    const SimTK::Vector& U = s_.getU();
    for (int c = 0; c < n_; ++c) {
        if (!std::isfinite(Q[sys_.coord_q_[c]]) || !std::isfinite(U[sys_.coord_u_[c]])) {
            msg_ = "non-finite value or speed of coordinate '" + coord_names_[c] + "' at t = " +
                   std::to_string(s_.getTime());
            return STEP_NAN;
        }
    }
    try {
        sys_.system_.realize(s_, SimTK::Stage::Velocity);
    } catch (const std::exception& e) {
        msg_ = std::string("Simbody failed to realize the state: ") + e.what();
        return STEP_NAN;
    }
    path_geometry();
    int status = STEP_OK;
    F_state_ = SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0));
    mob_state_ = 0;
    if (!sys_.pairs_.empty()) {
        // body poses and velocities: path_geometry's per-body cache of this evaluation
        sys_.geom_poses(X_GB_.data(), poses_);
        const BodyKinematics bk{X_GB_.data(), V_GB_.data(), M_GB_.data()};
        PairResult r;
        for (int k = 0; k < sys_.n_contacts(); ++k) {
            sys_.eval_contact(bk, k, poses_, F_state_, r, h_);
            for (int a = 0; a < 3; ++a) {
                b_.contact_force[3 * k + a] = r.force[a];
                b_.contact_point[3 * k + a] = r.point[a];
            }
            const double bound = std::min(pen_frac_ * r.bound, max_pen_);
            if (status == STEP_OK && r.depth > bound) {
                std::ostringstream os;
                os << "contact '" << contact_names_[k] << "' penetrates " << r.depth << " m (> bound " << bound
                   << " m) at t = " << s_.getTime();
                msg_ = os.str();
                status = STEP_BLOWUP;
            }
        }
    }
    for (int i = 0; i < sys_.n_limit_forces(); ++i) {
        const LimitForce& L = sys_.limits_[i];
        double f = 0;
        if (L.enabled) {
            f = limit_force(L, Q[sys_.coord_q_[L.coord]], U[sys_.coord_u_[L.coord]]);
            mob_state_[sys_.coord_u_[L.coord]] += f;
        }
        b_.limit_force[i] = f;
    }
    return status;
}

int Stepper::assemble_forces() {
    const int np = sys_.n_paths();
    F_ = F_state_;
    mob_ = mob_state_;
    for (int m = 0; m < np; ++m) {
        const double T = b_.tension[m];
        if (T == 0 || !sys_.path_enabled_[m]) continue;
        if (!std::isfinite(T)) {
            msg_ = "non-finite muscle tension of path #" + std::to_string(m);
            return STEP_NAN;
        }
        for (int e = pf_start_[m]; e < pf_start_[m + 1]; ++e) F_[pf_body_[e]] += T * pf_force_[e];
        for (int e = pm_start_[m]; e < pm_start_[m + 1]; ++e) mob_[pm_u_[e]] += T * pm_coef_[e];
    }
    for (int i = 0; i < sys_.n_actuators(); ++i) {
        const Actuator& A = sys_.actuators_[i];
        if (!A.enabled) continue;
        const double c = b_.control[i];
        if (!std::isfinite(c)) {
            msg_ = "non-finite actuator control #" + std::to_string(i);
            return STEP_NAN;
        }
        mob_[sys_.coord_u_[A.coord]] += std::min(std::max(c, A.min_control), A.max_control) * A.optimal_force;
    }
    for (int c = 0; c < n_; ++c) {
        const double g = b_.genforce[c];
        if (g == 0) continue;
        if (!std::isfinite(g)) {
            msg_ = "non-finite generalized force on coordinate '" + coord_names_[c] + "'";
            return STEP_NAN;
        }
        mob_[sys_.coord_u_[c]] += g;
    }
    sys_.discrete_.setAllBodyForces(s_, F_);
    sys_.discrete_.setAllMobilityForces(s_, mob_);
    return STEP_OK;
}

int Stepper::step(double t_in) {
    sync(t_in);
    if (status_ == STEP_NAN) return status_;  // nothing to step from
    // 1. forces
    if (const int st = assemble_forces(); st != STEP_OK) return st;
    Qbak_ = s_.getQ();
    Ubak_ = s_.getU();
    t_bak_ = s_.getTime();
    int status = STEP_OK;
    try {
        // 2. accelerations
        realize_udot();
        // 3. update
        SimTK::Vector& U = s_.updU();
        for (int i = 0; i < U.size(); ++i) U[i] += h_ * udot_[i];
        for (int c : sys_.locks_) U[sys_.coord_u_[c]] = 0;
        for (size_t i = 0; i < sys_.couplers_.size(); ++i) {
            const Coupler& k = sys_.couplers_[i];
            const double x = s_.getQ()[sys_.coord_q_[k.independent]];
            U[sys_.coord_u_[k.dependent]] = sys_.coupler_fns_[i]->deriv(x, 1) * U[sys_.coord_u_[k.independent]];
        }
        sys_.matter_.multiplyByN(s_, false, s_.getU(), qdot_);
        SimTK::Vector& Q = s_.updQ();
        for (int i = 0; i < Q.size(); ++i) Q[i] += h_ * qdot_[i];
        for (size_t i = 0; i < sys_.locks_.size(); ++i) Q[sys_.coord_q_[sys_.locks_[i]]] = q_lock_[i];
        SimTK::Vector& U2 = s_.updU();
        enforce_couplers(Q, U2);
        s_.setTime(t_bak_ + h_);
        // 4. checks
        for (int c = 0; c < n_ && status == STEP_OK; ++c) {
            const double qv = Q[sys_.coord_q_[c]], uv = U2[sys_.coord_u_[c]];
            if (!std::isfinite(qv) || !std::isfinite(uv)) {
                msg_ = "non-finite value or speed of coordinate '" + coord_names_[c] + "' at t = " +
                       std::to_string(s_.getTime());
                status = STEP_NAN;
            } else if (std::fabs(uv) > max_speed_) {
                std::ostringstream os;
                os << "speed of coordinate '" << coord_names_[c] << "' is " << uv << " (|u| > " << max_speed_
                   << ") at t = " << s_.getTime();
                msg_ = os.str();
                status = STEP_BLOWUP;
            }
        }
        // 5. evaluate the new state
        if (status == STEP_OK) status = evaluate_current();
    } catch (const std::exception& e) {
        msg_ = std::string("Simbody failed during the step: ") + e.what();
        status = STEP_NAN;
    }
    if (status != STEP_OK) {
        const std::string why = msg_;
        s_.updQ() = Qbak_;
        s_.updU() = Ubak_;
        s_.setTime(t_bak_);
        status_ = evaluate_current();
        msg_ = why;
        write_buffers();
        return status;
    }
    status_ = STEP_OK;
    write_buffers();
    return STEP_OK;
}

int Stepper::step_n(int n, double t_in) {
    int st = STEP_OK;
    double t = t_in;
    for (int i = 0; i < n; ++i) {
        st = step(t);
        if (st != STEP_OK) break;
        t = time();
    }
    return st;
}

}  // namespace stsbio

namespace stsbio {

// Benchmark helper: seconds per step of Simbody's own SemiExplicitEulerIntegrator (fixed
// step dt, gravity only, couplers and -- if with_locks -- lock constraints active) from q, u.
// mode 1: only realize(Acceleration) after changing u (the dynamics cost of one step).
double simbody_seconds_per_step(System& sys, const double* q, const double* u, double dt, int n,
                                bool with_locks, int mode) {
    sys.require_finalized();
    SimTK::State s = sys.system_.getDefaultState();
    sys.matter_.setUseEulerAngles(s, true);
    sys.system_.realizeModel(s);
    if (with_locks) sys.apply_locks(s);
    sys.system_.realize(s, SimTK::Stage::Instance);
    for (int c = 0; c < sys.n_coordinates(); ++c) {
        s.updQ()[sys.coord_q_[c]] = q[c];
        s.updU()[sys.coord_u_[c]] = u[c];
    }
    if (with_locks)
        for (int c : sys.locks_) s.updU()[sys.coord_u_[c]] = 0;
    const auto t0 = std::chrono::steady_clock::now();
    if (mode == 1) {
        for (int i = 0; i < n; ++i) {
            s.updU()[0] += 1e-12;
            sys.system_.realize(s, SimTK::Stage::Acceleration);
        }
    } else {
        SimTK::SemiExplicitEulerIntegrator integ(sys.system_, dt);
        integ.setAllowInterpolation(false);
        integ.setProjectEveryStep(false);
        integ.initialize(s);
        const double tend = n * dt;
        int guard = 0;
        while (integ.getTime() < tend - 0.5 * dt && guard++ < 4 * n) integ.stepTo(tend);
    }
    const auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double>(t1 - t0).count() / n;
}

}  // namespace stsbio
