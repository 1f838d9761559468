// Broad phase of a contact pair: do the pair's bounding spheres (or a bounding sphere and a
// half-space) keep apart?  Then no narrow-phase test (contact_geometry.cpp) can find a
// penetration, and the Stepper reports force 0 without running it.
//
// Bounding sphere of a geometry, centred at its frame's origin (ContactGeom::bounding_radius):
// sphere r, capsule half_length + r, box |half_dims| (half diagonal); a half-space has none
// (it is tested as the plane itself).  Every narrow-phase point lies inside the bounding
// sphere (the capsule-box golden section only ever reports a depth <= the true one), so a
// pair whose gap exceeds kMargin has depth < 0 in every narrow test: its force is exactly
// the 0 the narrow phase would give.  kMargin (1 nm) keeps round-off at the boundary on the
// narrow-phase side.  CM_SMOOTH pairs never use it (their force is never exactly 0).
#include "shim.hpp"

#include <cmath>
#include <limits>

namespace stsbio {

namespace {
constexpr double kMargin = 1e-9;  // m
}  // namespace

double bounding_radius(const ContactGeom& g) {
    switch (g.kind) {
    case G_SPHERE: return g.radius;
    case G_CAPSULE: return g.half_length + g.radius;
    case G_BOX: return g.half_dims.norm();
    default: return std::numeric_limits<double>::infinity();  // half-space
    }
}

bool broadphase_separated(const ContactGeom& a, const GeomPose& pa, const ContactGeom& b, const GeomPose& pb,
                          double& gap, SimTK::Vec3& point) {
    const bool ha = a.kind == G_HALFSPACE, hb = b.kind == G_HALFSPACE;
    if (ha && hb) return false;
    if (ha || hb) {
        const ContactGeom& g = ha ? b : a;
        const SimTK::Transform& Xg = ha ? pb.X : pa.X;
        const SimTK::Transform& Xh = ha ? pa.X : pb.X;
        const SimTK::Vec3 n = -Xh.R().col(0).asVec3();  // outward normal of the half-space
        const SimTK::Vec3 c = Xg.p();
        const double s = dot(c - Xh.p(), n) - g.bounding_radius;
        if (!(s > kMargin)) return false;  // also NaN: leave it to the narrow phase
        gap = s;
        point = c - n * (g.bounding_radius + 0.5 * s);
        return true;
    }
    const SimTK::Vec3 d = pa.X.p() - pb.X.p();
    const double dist = d.norm();
    const double s = dist - a.bounding_radius - b.bounding_radius;
    if (!(s > kMargin)) return false;
    gap = s;
    point = pb.X.p() + d * ((b.bounding_radius + 0.5 * s) / dist);
    return true;
}

}  // namespace stsbio
