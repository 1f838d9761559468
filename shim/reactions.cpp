// Joint reaction loads by the Newton-Euler (free-body) method.
//
// For every body b, tip to base: the load its mobilizer applies to it (at the origin of the
// mobilizer's outboard frame M, expressed in ground) is what makes the body move as udot
// says, given the forces applied to it directly (gravity and, in a Stepper, contacts and
// muscle path forces) and the loads its children's mobilizers take from it:
//   F_j(b) = m a_com - m g - F_app(b) + sum_children F_j(c)
//   M_j(b) = I_c alpha + w x I_c w + (p_com - p_M) x (m a_com - m g) - M_app(b) about p_M
//            + sum_children [M_j(c) + (p_M(c) - p_M(b)) x F_j(c)]
// Mobility forces (actuators, limit forces, constraint multipliers of locks and couplers,
// moving-path-point terms) act inside the joints, so they are part of these loads, as in
// OpenSim's Joint::calcReactionOnChildExpressedInGround.
#include "shim.hpp"

namespace stsbio {

void System::newton_euler_reactions(const SimTK::State& s, const SimTK::Vector& udot_sys,
                                    const SimTK::Vector_<SimTK::SpatialVec>* F_app, double* out) const {
    SimTK::Vector_<SimTK::SpatialVec> A;
    matter_.calcBodyAccelerationFromUDot(s, udot_sys, A);
    const int nb = matter_.getNumBodies();
    // Per body: the spatial force that its mobilizer applies to it, about Mo, in ground.
    std::vector<SimTK::Vec3> Mj(nb, SimTK::Vec3(0)), Fj(nb, SimTK::Vec3(0)), pM(nb, SimTK::Vec3(0));
    for (int b = 1; b < nb; ++b) {
        const auto& m = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(b));
        pM[b] = m.getBodyTransform(s) * m.getOutboardFrame(s).p();
    }
    for (int b = nb - 1; b >= 1; --b) {  // children have larger indices than parents
        const auto& m = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(b));
        const SimTK::Transform& X = m.getBodyTransform(s);
        const SimTK::MassProperties& mp = m.getBodyMassProperties(s);
        const double mass = mp.getMass();
        const SimTK::Vec3 r = X.R() * mp.getMassCenter();  // origin -> com, in ground
        const SimTK::Vec3 pc = X.p() + r;
        const SimTK::Vec3& w = m.getBodyAngularVelocity(s);
        const SimTK::Vec3& alpha = A[b][0];
        const SimTK::Vec3& ao = A[b][1];
        const SimTK::Vec3 acom = ao + alpha % r + w % (w % r);
        const SimTK::Mat33 Ic = X.R() * mp.calcCentralInertia().toMat33() * ~X.R();
        const SimTK::Vec3 Fnet = mass * acom;
        const SimTK::Vec3 Mnet_c = Ic * alpha + w % (Ic * w);
        const SimTK::Vec3 Fg = mass * gravity_;
        const SimTK::Vec3 d = pc - pM[b];
        // joint force = net - gravity - applied + (what this body transmits to its children)
        Fj[b] += Fnet - Fg;
        Mj[b] += Mnet_c + d % (Fnet - Fg);
        if (F_app) {  // applied spatial force about the body origin X.p(), in ground
            const SimTK::SpatialVec& fa = (*F_app)[b];
            Fj[b] -= fa[1];
            Mj[b] -= fa[0] + (X.p() - pM[b]) % fa[1];
        }
        const int parent = m.getParentMobilizedBody().getMobilizedBodyIndex();
        if (parent >= 1) {  // the parent must supply this body's joint load too
            Fj[parent] += Fj[b];
            Mj[parent] += Mj[b] + (pM[b] - pM[parent]) % Fj[b];
        }
    }
    for (int b = 1; b < nb; ++b) {
        double* o = out + 6 * (b - 1);
        for (int k = 0; k < 3; ++k) { o[k] = Mj[b][k]; o[3 + k] = Fj[b][k]; }
    }
}

void System::reaction_forces(const double* q, const double* u, double t, const double* udot, double* out) {
    load(q, u, t);
    system_.realize(work_, SimTK::Stage::Velocity);
    SimTK::Vector a;
    udot_coord_to_system(udot, a);
    newton_euler_reactions(work_, a, nullptr, out);
}

int Stepper::joint_reactions(double t_in, double* out) {
    const int nrow = nb_ - 1;
    auto fill_nan = [&] {
        for (int i = 0; i < 6 * nrow; ++i) out[i] = std::numeric_limits<double>::quiet_NaN();
    };
    sync(t_in);
    if (status_ == STEP_NAN) { fill_nan(); return status_; }
    const int st = assemble_forces();
    if (st != STEP_OK) { fill_nan(); return st; }
    try {
        realize_udot();
        sys_.newton_euler_reactions(s_, udot_, &F_, out);
    } catch (const std::exception& e) {
        msg_ = std::string("Simbody failed to compute accelerations: ") + e.what();
        fill_nan();
        return STEP_NAN;
    }
    return STEP_OK;
}

}  // namespace stsbio
