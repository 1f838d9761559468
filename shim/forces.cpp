// Generalized and path forces applied by the Stepper:
//
// * CoordinateLimitForce, OpenSim's form (CoordinateLimitForce.cpp): with w = pi/180 for
//   rotational coordinates (1 otherwise), q_up = w*upper_limit, K_up = upper_stiffness/w,
//   damping/w, and Simbody smooth steps
//     K_up(q)  = Step(0 -> K_up  over [q_up, q_up + w*transition])
//     K_low(q) = Step(K_low -> 0 over [q_low - w*transition, q_low])
//   f = -K_up(q)(q - q_up) + K_low(q)(q_low - q) - damp*(K_up(q)/K_up + K_low(q)/K_low)*qdot.
//   (A zero stiffness contributes no damping, where OpenSim would divide 0 by 0.)
// * Muscle path tension: a tension T pulls every straight segment of the active path
//   together: +T*e at its start point and -T*e at its end point (e: unit vector start -> end),
//   applied to the points' bodies.  A MovingPathPoint also gets the generalized force
//   f_point . dp/dq on the coordinate that moves it (per axis, each axis on its own
//   coordinate), so that the generalized force equals T * (-dL/dq) exactly (OpenSim's
//   GeometryPath::addInEquivalentForces applies the same terms, but skips segments whose
//   two points are on one body, and puts all three axes on the x coordinate).
#include "shim.hpp"

#include <cmath>

namespace stsbio {
namespace {

inline double step_up(double x) {  // SimTK::stepUp: 0 for x <= 0, 1 for x >= 1
    if (x <= 0) return 0.0;
    if (x >= 1) return 1.0;
    return x * x * x * (10 + x * (6 * x - 15));
}

// SimTK::Function::Step(y0, y1, x0, x1)
inline double smooth_step(double y0, double y1, double x0, double x1, double x) {
    if (x1 == x0) return x < x0 ? y0 : y1;
    return y0 + (y1 - y0) * step_up((x - x0) / (x1 - x0));
}

}  // namespace

double limit_force(const LimitForce& f, double q, double qdot) {
    const double K_up = smooth_step(0.0, f.Kup, f.qup, f.qup + f.w_trans, q);
    const double K_low = smooth_step(f.Klow, 0.0, f.qlow - f.w_trans, f.qlow, q);
    const double f_up = -K_up * (q - f.qup);
    const double f_low = K_low * (f.qlow - q);
    const double s = (f.Kup != 0 ? K_up / f.Kup : 0.0) + (f.Klow != 0 ? K_low / f.Klow : 0.0);
    return f_up + f_low - f.damp * s * qdot;
}

void Stepper::path_geometry() {
    const System& S = sys_;
    const int np = S.n_paths();
    pf_body_.clear();
    pf_force_.clear();
    pm_u_.clear();
    pm_coef_.clear();
    // body poses and velocities once (each Simbody accessor is a checked cache lookup)
    for (int b = 0; b < nb_; ++b) {
        const auto& mb = S.matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(b));
        X_GB_[b] = mb.getBodyTransform(s_);
        V_GB_[b] = mb.getBodyVelocity(s_);
    }
    // scratch per point of one path (capacity reserved in the constructor)
    for (int m = 0; m < np; ++m) {
        pf_start_[m] = static_cast<int>(pf_body_.size());
        pm_start_[m] = static_cast<int>(pm_u_.size());
        double L = 0, Ld = 0;
        bool have = false;
        SimTK::Vec3 px, pv;
        int prev = -1;  // index of the previous active point
        SimTK::Vec3 prev_e(0);
        const int k0 = S.path_start_[m], k1 = S.path_start_[m + 1];
        const bool on = S.path_enabled_[m] != 0;
        for (int k = k0; k <= k1; ++k) {
            // The force at an active point is the sum of +e (segment after) and -e (segment
            // before); it is applied when we know both, i.e. when the next point is found.
            SimTK::Vec3 x, v;
            bool active = false;
            if (k < k1) {
                const PathPoint& p = S.points_[k];
                if (!S.point_active(s_, p)) continue;
                active = true;
                const SimTK::Transform& X = X_GB_[p.mobod];
                const SimTK::SpatialVec& V = V_GB_[p.mobod];
                const SimTK::Vec3 sB = S.point_location_in_body(s_, p);
                const SimTK::Vec3 r = X.R() * sB;  // as findStation{Location,Velocity}InGround
                x = X.p() + r;
                v = V[1] + V[0] % r;
                if (p.kind == 2) v += X.R() * S.point_velocity_in_body(s_, p);
            }
            SimTK::Vec3 e(0);
            if (active && have) {
                const SimTK::Vec3 d = x - px;
                const double len = d.norm();
                L += len;
                if (len > 1e-15) {
                    e = d / len;
                    Ld += dot(v - pv, e);
                }
            }
            if (on && prev >= 0) {
                // finish the previous point: force per unit tension = e_after - e_before
                const SimTK::Vec3 f = e - prev_e;
                const PathPoint& p = S.points_[prev];
                if (p.mobod != 0) {
                    const SimTK::Vec3 r = px - X_GB_[p.mobod].p();
                    const SimTK::SpatialVec sv(r % f, f);
                    int e_i = -1;
                    for (int j = pf_start_[m]; j < static_cast<int>(pf_body_.size()); ++j)
                        if (pf_body_[j] == p.mobod) { e_i = j; break; }
                    if (e_i < 0) {
                        pf_body_.push_back(p.mobod);
                        pf_force_.push_back(sv);
                    } else {
                        pf_force_[e_i] += sv;
                    }
                }
                if (p.kind == 2) {
                    const size_t pi = static_cast<size_t>(prev);
                    const SimTK::Rotation R = X_GB_[p.mobod].R() * p.X_BF.R();
                    for (int a = 0; a < 3; ++a) {
                        const ScalarFunction* fn = S.point_fns_[3 * pi + a].get();
                        if (!fn) continue;
                        const int c = p.fcoord[a];
                        const double dq = S.moving_point_rate(s_, p, a, *fn);
                        const double coef = dot(f, R.col(a)) * dq;
                        if (coef != 0) {
                            pm_u_.push_back(S.coord_u_[c]);
                            pm_coef_.push_back(coef);
                        }
                    }
                }
            }
            if (!active) break;
            prev = k;
            prev_e = e;
            px = x;
            pv = v;
            have = true;
        }
        b_.path_length[m] = L;
        b_.path_speed[m] = Ld;
    }
    pf_start_[np] = static_cast<int>(pf_body_.size());
    pm_start_[np] = static_cast<int>(pm_u_.size());
}

}  // namespace stsbio
