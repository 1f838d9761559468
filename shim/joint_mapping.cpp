// CustomJoints that a native Simbody mobilizer reproduces exactly.
//
// OpenSim builds every CustomJoint as MobilizedBody::FunctionBased, whose mobilizer
// transform is (Simbody's FunctionBasedImpl)
//     X_FM(q) = ( R0(th0) R1(th1) R2(th2),  tau0 t0 + tau1 t1 + tau2 t2 )
// with Ri(th) a rotation by th about the normalized rotation axis i, tj the normalized
// translation axes, th/tau the axis functions of q; and u = qdot.  That is a generic
// Custom mobilizer (function calls through SimTK::Vector arguments, H matrices through
// cache entries), several times dearer than a native one.  When every function is affine
// (Constant, LinearFunction, a degree <= 1 polynomial, a MultiplierFunction of those),
// each moving axis is driven by its own coordinate with slope +-1, and the moving axes
// are orthonormal (and no constant rotation precedes a moving one: see below), the same
// X_FM(q) is
//     X_FM(q) = A * X_native(q') * C        (A, C constant transforms, q' a permutation of q)
// for a native mobilizer with u = qdot too (Pin, Slider, Planar, Gimbal, Bushing); so the
// body moves identically (to round-off), with the same generalized coordinates, speeds
// and forces.  A is folded into the parent frame F and C into the child frame M (C is a
// pure rotation: M's origin, where joint reactions are reported, does not move).
#include "shim.hpp"

#include <cmath>

namespace stsbio {
namespace {

// value = slope * x + icept?
bool affine(const std::vector<FunctionSpec>& t, int id, double& slope, double& icept) {
    if (id < 0 || id >= static_cast<int>(t.size())) return false;
    const FunctionSpec& f = t[id];
    const auto& p = f.params;
    switch (f.kind) {
    case FN_CONSTANT: slope = 0; icept = p.empty() ? 0.0 : p[0]; return true;
    case FN_LINEAR: if (p.size() != 2) return false; slope = p[0]; icept = p[1]; return true;
    case FN_POLYNOMIAL: {  // highest power first
        const size_t n = p.size();
        for (size_t i = 0; i + 2 < n; ++i)
            if (p[i] != 0) return false;
        slope = n >= 2 ? p[n - 2] : 0.0;
        icept = n >= 1 ? p[n - 1] : 0.0;
        return true;
    }
    case FN_MULTIPLIER: {
        if (f.inner < 0 || f.inner >= id || !affine(t, f.inner, slope, icept)) return false;
        const double s = p.empty() ? 1.0 : p[0];
        slope *= s; icept *= s;
        return true;
    }
    default: return false;
    }
}

bool same(const SimTK::Vec3& a, const SimTK::Vec3& b) { return (a - b).norm() < 1e-12; }

// R = [c0 c1 c2] if the columns are orthonormal and right-handed.
bool frame_from_columns(const SimTK::Vec3& c0, const SimTK::Vec3& c1, const SimTK::Vec3& c2,
                        SimTK::Rotation& R) {
    if (std::fabs(dot(c0, c1)) > 1e-12 || std::fabs(dot(c0, c2)) > 1e-12 || std::fabs(dot(c1, c2)) > 1e-12)
        return false;
    if (!same(c0 % c1, c2)) return false;
    SimTK::Mat33 m;
    m.col(0) = c0; m.col(1) = c1; m.col(2) = c2;
    R = SimTK::Rotation(m);  // re-orthonormalized (round-off)
    return true;
}

}  // namespace

bool map_custom_joint(const std::vector<FunctionSpec>& table, int nc, const std::vector<SimTK::Vec3>& axes_in,
                      const std::vector<int>& axis_fn, const std::vector<std::vector<int>>& args,
                      NativeJoint& out) {
    SimTK::Vec3 ax[6];
    double slope[6], icept[6];
    int coord[6];
    std::vector<int> used(nc, 0);
    for (int i = 0; i < 6; ++i) {
        const double len = axes_in[i].norm();
        if (!(len > 0)) return false;
        ax[i] = axes_in[i] / len;
        if (!affine(table, axis_fn[i], slope[i], icept[i])) return false;
        coord[i] = -1;
        if (slope[i] == 0) continue;
        if (std::fabs(slope[i]) != 1.0 || args[i].size() != 1) return false;
        coord[i] = args[i][0];
        if (coord[i] < 0 || coord[i] >= nc || used[coord[i]]++) return false;  // one axis per coordinate
    }
    for (int j = 0; j < nc; ++j)
        if (!used[j]) return false;
    std::vector<int> rm, tm;  // moving rotation / translation axes
    for (int i = 0; i < 3; ++i)
        if (coord[i] >= 0) rm.push_back(i);
    for (int i = 3; i < 6; ++i)
        if (coord[i] >= 0) tm.push_back(i);
    auto b = [&](int i) { return slope[i] * ax[i]; };  // signed unit axis of a moving axis
    auto rot = [&](int i, double th) { return SimTK::Rotation(th, SimTK::UnitVec3(ax[i])); };
    auto rot_const = [&](int i0, int i1) {  // product of the constant rotations i0 <= i < i1
        SimTK::Rotation R;  // identity
        for (int i = i0; i < i1; ++i) R = R * rot(i, icept[i]);
        return R;
    };
    SimTK::Vec3 p_c(0);  // constant part of the translation
    for (int i = 3; i < 6; ++i) p_c += icept[i] * ax[i];
    out.slot.assign(nc, -1);
    const SimTK::Transform T_c(SimTK::Rotation(), p_c);

    // FunctionBased's H matrix ignores a constant rotation that precedes a moving one (its
    // velocities then disagree with its positions); OpenSim simulates with that H, so such
    // joints stay FunctionBased.
    for (int k = 0; k < (rm.empty() ? 0 : rm[0]); ++k)
        if (icept[k] != 0) return false;
    if (rm.size() == 1 && tm.empty()) {  // Pin about the z axis of F'
        const int i = rm[0];
        const SimTK::Rotation R0(SimTK::UnitVec3(b(i)), SimTK::ZAxis);
        out.type = NativeJoint::PIN;
        out.A = T_c * SimTK::Transform(rot(i, icept[i]) * R0);
        out.C = SimTK::Transform(~R0 * rot_const(i + 1, 3));
        out.slot[coord[i]] = 0;
        return true;
    }
    if (rm.empty() && tm.size() == 1) {  // Slider along the x axis of F'
        const int i = tm[0];
        const SimTK::Rotation R0(SimTK::UnitVec3(b(i)), SimTK::XAxis);
        out.type = NativeJoint::SLIDER;
        out.A = T_c * SimTK::Transform(R0);
        out.C = SimTK::Transform(~R0 * rot_const(0, 3));
        out.slot[coord[i]] = 0;
        return true;
    }
    for (int i : rm)
        if (icept[i] != 0) return false;  // offsets between moving rotations do not fold
    if (rm.size() == 1 && tm.size() == 2) {  // Planar: rotation about z, translation in x, y
        const int i = rm[0];
        SimTK::Rotation R0;
        int t0 = tm[0], t1 = tm[1];
        if (!frame_from_columns(b(t0), b(t1), b(i), R0)) {
            std::swap(t0, t1);
            if (!frame_from_columns(b(t0), b(t1), b(i), R0)) return false;
        }
        out.type = NativeJoint::PLANAR;
        out.A = T_c * SimTK::Transform(R0);
        out.C = SimTK::Transform(~R0 * rot_const(i + 1, 3));
        out.slot[coord[i]] = 0;
        out.slot[coord[t0]] = 1;
        out.slot[coord[t1]] = 2;
        return true;
    }
    if (rm.size() == 3 && (tm.empty() || tm.size() == 3)) {  // Gimbal / Bushing (body-fixed x-y-z)
        SimTK::Rotation R0;
        if (!frame_from_columns(b(0), b(1), b(2), R0)) return false;
        for (int i = 0; i < 3; ++i) out.slot[coord[i]] = i;
        if (tm.size() == 3) {
            int taken[3] = {0, 0, 0};
            for (int i : tm) {
                int k = 0;
                while (k < 3 && !same(b(i), b(k))) ++k;
                if (k == 3 || taken[k]++) return false;  // not one of the rotation axes
                out.slot[coord[i]] = 3 + k;
            }
        }
        out.type = tm.empty() ? NativeJoint::GIMBAL : NativeJoint::BUSHING;
        out.A = T_c * SimTK::Transform(R0);
        out.C = SimTK::Transform(~R0);
        return true;
    }
    return false;
}

}  // namespace stsbio
