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

inline Vec3 point_velocity(const SimTK::MobilizedBody& mb, const SimTK::State& s, const Vec3& P) {
    return mb.getBodyOriginVelocity(s) + mb.getBodyAngularVelocity(s) % (P - mb.getBodyOriginLocation(s));
}

inline void apply(const SimTK::MobilizedBody& mb, const SimTK::State& s, const Vec3& P, const Vec3& f,
                  SimTK::Vector_<SpatialVec>& F) {
    const int b = mb.getMobilizedBodyIndex();
    if (b == 0) return;
    F[b] += SpatialVec((P - mb.getBodyOriginLocation(s)) % f, f);
}

// 1/m_eff of one body at ground point P along unit normal n (0 for ground).
double inverse_effective_mass(const SimTK::MobilizedBody& mb, const SimTK::State& s, const Vec3& P,
                              const Vec3& n) {
    if (mb.getMobilizedBodyIndex() == 0) return 0.0;
    const SimTK::MassProperties& mp = mb.getBodyMassProperties(s);
    const double m = mp.getMass();
    if (!(m > 0)) return 0.0;
    const SimTK::Rotation& R = mb.getBodyRotation(s);
    const Vec3 com = mb.getBodyOriginLocation(s) + R * mp.getMassCenter();
    const Vec3 rn = ~R * ((P - com) % n);                     // body frame
    const SimTK::Inertia Ic = mp.calcCentralInertia();
    const SimTK::Mat33 I = Ic.toMat33();
    const double det = SimTK::det(I);
    if (!(det > 0)) return 1.0 / m;
    return 1.0 / m + dot(rn, SimTK::inverse(I) * rn);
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

void System::geom_poses(const SimTK::State& s, std::vector<GeomPose>& poses) const {
    poses.resize(geoms_.size());
    for (size_t i = 0; i < geoms_.size(); ++i) {
        const auto& mb = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(geoms_[i].mobod));
        poses[i].X = mb.getBodyTransform(s) * geoms_[i].X_BG;
    }
}

void System::eval_contact(const SimTK::State& s, int k, const std::vector<GeomPose>& poses,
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
    const auto& ma = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(ga.mobod));
    const auto& mbb = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(gb.mobod));
    if (p.model == CM_SMOOTH) {
        const Vec3 c = poses[p.a].X.p();
        const SimTK::Transform& Xh = poses[p.b].X;
        const Vec3 normal = Xh.R().col(0).asVec3();
        const double rad = ga.radius;
        const double ind = dot(c - Xh.p(), normal) + rad;
        const Vec3 P = c + rad * normal - 0.5 * ind * normal;
        const Vec3 v = point_velocity(ma, s, P) - point_velocity(mbb, s, P);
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
        apply(ma, s, P, -force, F);
        apply(mbb, s, P, force, F);
        r.force = -force;
        r.point = P;
        r.depth = ind;
        return;
    }
    ContactPoint cps[2];
    const int n = collide(ga, poses[p.a], gb, poses[p.b], cps);
    double wsum = 0;
    Vec3 wp(0);
    for (int i = 0; i < n; ++i) {
        const ContactPoint& c = cps[i];
        r.depth = std::max(r.depth, c.depth);
        if (!(c.depth > 0)) continue;
        const Vec3 v = point_velocity(ma, s, c.point) - point_velocity(mbb, s, c.point);
        double dt_over_m = 0;
        if (dt > 0 && p.model == CM_HYFYDY && p.dissipation > 0)
            dt_over_m = dt * (inverse_effective_mass(ma, s, c.point, c.normal) +
                              inverse_effective_mass(mbb, s, c.point, c.normal));
        const Vec3 f = point_contact_force(p, c, v, dt_over_m);
        apply(ma, s, c.point, f, F);
        apply(mbb, s, c.point, -f, F);
        r.force += f;
        const double w = f.norm();
        wsum += w;
        wp += w * c.point;
    }
    if (wsum > 0) r.point = wp / wsum;
    else if (n > 0) r.point = cps[0].point;
}

}  // namespace stsbio
