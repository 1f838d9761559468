// Contact forces of the Stepper, one contact pair at a time (geometry: contact_geometry.cpp).
//
// Models (d: penetration, ddot: its rate, R: Hertz radius, v_t: tangential slip velocity):
// * CM_HYFYDY (stsbio ContactForceSpec, the Hyfydy/SCONE form):
//     F_n = (4/3) E sqrt(R) d^1.5 (1 + 1.5 c ddot), clamped at 0;
//     friction  F_f = F_n mu(v) + viscous * |v_t|, opposing v_t, with Simbody's Stribeck-like
//     mu(v) = min(v/v_tr, 1) (mu_d + 2 (mu_s - mu_d) / (1 + (v/v_tr)^2))  (mu_s at v = v_tr).
// * CM_HUNT_CROSSLEY (OpenSim HuntCrossleyForce = Simbody HuntCrossleyForce, both surfaces
//   with the same parameters): k = E^(2/3)/2, f = (4/3) k d sqrt(R k d) (1 + 1.5 c ddot);
//   normal force max(f, 0); friction max(f, 0) (mu(v) + viscous |v_t|).  (Simbody uses f
//   unclamped in the friction term, so it pushes along the slip when f < 0; we do not.)
// * CM_SMOOTH (OpenSim SmoothSphereHalfSpaceForce = Simbody SmoothSphereHalfSpaceForce),
//   exactly as Simbody 4's SmoothSphereHalfSpaceForceImpl::calcForce: k = E^(2/3)/2,
//   f_h = (4/3) k sqrt(r k) (d^2 + cf)^(3/4) (1/2 + tanh(bd d)/2),
//   f_hc = f_h (1 + 1.5 c ddot) (1/2 + tanh(bv (ddot + 2/(3c)))/2),
//   slip s = sqrt(|v_t|^2 + cf), friction f_hc (mu(s) + viscous s) along -v_t/s; the force
//   acts at the sphere's surface point along the normal, moved back by d/2.  It is never
//   exactly zero (the smoothing keeps a tiny force out of contact).
//
// Body poses and velocities come from the evaluation's per-body cache (BodyKinematics, filled
// by Stepper::path_geometry), not from Simbody per contact; pairs that the broad phase
// (contact_broadphase.cpp) separates report force 0 without a narrow-phase test (never
// CM_SMOOTH pairs).
//
// Damping over a fixed step (CM_HYFYDY only, when the Stepper passes its dt): the damping
// part of F_n, b*ddot with b = 1.5 c F_elastic, is taken linearly implicit in the
// penetration rate: b*ddot / (1 + b*dt/m_eff), m_eff the effective mass of the two bodies
// at the contact point along the normal (each body on its own: 1/m_eff = sum of
// 1/m + (r x n).I^-1.(r x n)).  Explicit damping at a 1 ms step rings (period-2 force
// oscillation) and then diverges when a light body (a foot: m_eff ~ 0.4 kg at the toe)
// carries a large load (b*dt/m_eff ~ 1-2); the implicit form is the same to first order in
// b*dt/m_eff and stays stable.  Static forces (ddot = 0) are unchanged.
#include "shim.hpp"

#include <algorithm>
#include <cmath>

namespace stsbio {
namespace {

using SimTK::SpatialVec;
using SimTK::Vec3;

inline double stribeck(double vrel, double us, double ud) {
    return std::min(vrel, 1.0) * (ud + 2 * (us - ud) / (1 + vrel * vrel));
}

// Body kinematics from the evaluation's cache (BodyKinematics): the same values, and the
// same arithmetic, as Simbody's getBodyOriginVelocity/getBodyAngularVelocity/... accessors.
inline Vec3 point_velocity(const BodyKinematics& bk, int b, const Vec3& P) {
    const SpatialVec& V = bk.V[b];
    return V[1] + V[0] % (P - bk.X[b].p());
}

inline void apply(const BodyKinematics& bk, int b, const Vec3& P, const Vec3& f, SimTK::Vector_<SpatialVec>& F) {
    if (b == 0) return;
    F[b] += SpatialVec((P - bk.X[b].p()) % f, f);
}

// 1/m_eff of one body at ground point P along unit normal n (0 for ground).
double inverse_effective_mass(const BodyKinematics& bk, int b, const Vec3& P, const Vec3& n) {
    if (b == 0) return 0.0;
    const BodyMass& mp = bk.M[b];
    const double m = mp.mass;
    if (!(m > 0)) return 0.0;
    const SimTK::Rotation& R = bk.X[b].R();
    const Vec3 com = bk.X[b].p() + R * mp.com;
    const Vec3 rn = ~R * ((P - com) % n);                     // body frame
    if (!mp.invertible) return 1.0 / m;
    return 1.0 / m + dot(rn, mp.inv_inertia * rn);
}

// Force on a for one contact point (depth > 0) given v = v_a - v_b at the point;
// dt_over_m = dt / m_eff (0: explicit damping).
Vec3 point_contact_force(const ContactPair& p, const ContactPoint& c, const Vec3& v, double dt_over_m = 0) {
    const double vn = dot(v, c.normal);   // separation rate
    const double ddot = -vn;              // penetration rate
    const Vec3 vt = v - vn * c.normal;
    const double d = c.depth;
    double fn;
    if (p.model == CM_HYFYDY) {
        const double fe = (4.0 / 3.0) * p.stiffness * std::sqrt(c.radius) * d * std::sqrt(d);
        const double b = 1.5 * p.dissipation * fe;
        fn = fe + b * ddot / (1.0 + b * dt_over_m);
    } else {  // Hunt-Crossley
        const double k = 0.5 * std::pow(p.stiffness, 2.0 / 3.0);
        fn = (4.0 / 3.0) * k * d * std::sqrt(c.radius * k * d) * (1 + 1.5 * p.dissipation * ddot);
    }
    if (!(fn > 0)) return Vec3(0);
    Vec3 f = fn * c.normal;
    const double vslip = vt.norm();
    if (vslip > 0) {
        const double mu = stribeck(vslip / p.vt, p.us, p.ud);
        const double ff = p.model == CM_HYFYDY ? fn * mu + p.uv * vslip : fn * (mu + p.uv * vslip);
        f -= (ff / vslip) * vt;
    }
    return f;
}

}  // namespace

void System::geom_poses(const SimTK::Transform* X_GB, std::vector<GeomPose>& poses) const {
    poses.resize(geoms_.size());
    for (size_t i = 0; i < geoms_.size(); ++i) poses[i].X = X_GB[geoms_[i].mobod] * geoms_[i].X_BG;
}

void System::body_mass_data(const SimTK::State& s, std::vector<BodyMass>& out) const {
    const int nb = matter_.getNumBodies();
    out.assign(nb, BodyMass());
    for (int b = 1; b < nb; ++b) {
        const SimTK::MassProperties& mp = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(b)).getBodyMassProperties(s);
        BodyMass& o = out[b];
        o.mass = mp.getMass();
        o.com = mp.getMassCenter();
        const SimTK::Mat33 I = mp.calcCentralInertia().toMat33();
        o.invertible = SimTK::det(I) > 0;
        if (o.invertible) o.inv_inertia = SimTK::inverse(I);
    }
}

void System::eval_contact(const BodyKinematics& bk, int k, const std::vector<GeomPose>& poses,
                          SimTK::Vector_<SpatialVec>& F, PairResult& r, double dt) const {
    const ContactPair& p = pairs_[k];
    const ContactGeom& ga = geoms_[p.a];
    const ContactGeom& gb = geoms_[p.b];
    r.force = Vec3(0);
    r.point = Vec3(0);
    r.depth = -1e300;
    double rmin = 1e300;
    for (const ContactGeom* g : {&ga, &gb})
        if (g->kind == G_SPHERE || g->kind == G_CAPSULE) rmin = std::min(rmin, g->radius);
    r.bound = rmin;
    if (!p.enabled) return;
    const int ma = ga.mobod, mbb = gb.mobod;
    if (p.model == CM_SMOOTH) {
        const Vec3 c = poses[p.a].X.p();
        const SimTK::Transform& Xh = poses[p.b].X;
        const Vec3 normal = Xh.R().col(0).asVec3();
        const double rad = ga.radius;
        const double ind = dot(c - Xh.p(), normal) + rad;
        const Vec3 P = c + rad * normal - 0.5 * ind * normal;
        const Vec3 v = point_velocity(bk, ma, P) - point_velocity(bk, mbb, P);
        const double vnormal = dot(v, normal);
        const Vec3 vtan = v - vnormal * normal;
        const double kk = 0.5 * std::pow(p.stiffness, 2.0 / 3.0);
        const double fh_pos = (4.0 / 3.0) * kk * std::sqrt(rad * kk) * std::pow(std::sqrt(ind * ind + p.cf), 1.5);
        const double fh = fh_pos * (0.5 + 0.5 * std::tanh(p.bd * ind));
        const double fhc_pos = fh * (1.0 + 1.5 * p.dissipation * vnormal);
        const double gate = p.dissipation == 0 ? 1.0
                                               : 0.5 + 0.5 * std::tanh(p.bv * (vnormal + 2.0 / (3.0 * p.dissipation)));
        const double fhc = fhc_pos * gate;
        Vec3 force = fhc * normal;
        const double vslip = std::sqrt(vtan.normSqr() + p.cf);
        const double ff = fhc * (stribeck(vslip / p.vt, p.us, p.ud) + p.uv * vslip);
        force += ff * vtan / vslip;
        apply(bk, ma, P, -force, F);
        apply(bk, mbb, P, force, F);
        r.force = -force;
        r.point = P;
        r.depth = ind;
        return;
    }
    if (contact_broadphase_) {
        double gap;
        if (broadphase_separated(ga, poses[p.a], gb, poses[p.b], gap, r.point)) {
            r.depth = -gap;
            return;
        }
    }
    ContactPoint cps[2];
    const int n = collide(ga, poses[p.a], gb, poses[p.b], cps);
    double wsum = 0;
    Vec3 wp(0);
    for (int i = 0; i < n; ++i) {
        const ContactPoint& c = cps[i];
        r.depth = std::max(r.depth, c.depth);
        if (!(c.depth > 0)) continue;
        const Vec3 v = point_velocity(bk, ma, c.point) - point_velocity(bk, mbb, c.point);
        double dt_over_m = 0;
        if (dt > 0 && p.model == CM_HYFYDY && p.dissipation > 0)
            dt_over_m = dt * (inverse_effective_mass(bk, ma, c.point, c.normal) +
                              inverse_effective_mass(bk, mbb, c.point, c.normal));
        const Vec3 f = point_contact_force(p, c, v, dt_over_m);
        apply(bk, ma, c.point, f, F);
        apply(bk, mbb, c.point, -f, F);
        r.force += f;
        const double w = f.norm();
        wsum += w;
        wp += w * c.point;
    }
    if (wsum > 0) r.point = wp / wsum;
    else if (n > 0) r.point = cps[0].point;
}

}  // namespace stsbio
