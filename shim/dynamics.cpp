// Mass matrix, forward dynamics (gravity + mobility forces, couplers enforced), inverse
// dynamics (gravity, constraints ignored: OpenSim's InverseDynamicsSolver).  Joint reaction
// loads are in reactions.cpp.
#include "shim.hpp"

namespace stsbio {

void System::udot_coord_to_system(const double* a, SimTK::Vector& out) const {
    const int n = n_coordinates();
    out.resize(work_.getNU());
    out = 0;
    for (int c = 0; c < n; ++c) out[coord_u_[c]] = a[c];
}

void System::gravity_body_forces(SimTK::Vector_<SimTK::SpatialVec>& F) const {
    // m g at each mass center, as a spatial force about the body origin, in ground.
    const int nb = matter_.getNumBodies();
    F.resize(nb);
    F = SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0));
    for (int b = 1; b < nb; ++b) {
        const auto& m = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(b));
        const double mass = m.getBodyMass(work_);
        const SimTK::Vec3 r = m.getBodyRotation(work_) * m.getBodyMassCenterStation(work_);
        const SimTK::Vec3 f = mass * gravity_;
        F[b] = SimTK::SpatialVec(r % f, f);
    }
}

void System::mass_matrix(const double* q, double* out) {
    load(q, nullptr, work_.getTime());
    system_.realize(work_, SimTK::Stage::Position);
    SimTK::Matrix M;
    matter_.calcM(work_, M);
    const int n = n_coordinates();
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) out[i * n + j] = M(coord_u_[i], coord_u_[j]);
}

void System::forward_dynamics(const double* q, const double* u, double t, const double* tau, double* udot) {
    load(q, u, t);
    SimTK::Vector f;
    if (tau) udot_coord_to_system(tau, f);
    else f = SimTK::Vector(work_.getNU(), 0.0);
    discrete_.setAllMobilityForces(work_, f);
    system_.realize(work_, SimTK::Stage::Acceleration);
    const SimTK::Vector& a = work_.getUDot();
    for (int c = 0; c < n_coordinates(); ++c) udot[c] = a[coord_u_[c]];
}

void System::inverse_dynamics(const double* q, const double* u, double t, const double* udot,
                              const double* tau_applied, double* tau) {
    load(q, u, t);
    system_.realize(work_, SimTK::Stage::Velocity);
    SimTK::Vector a, f, r;
    udot_coord_to_system(udot, a);
    if (tau_applied) udot_coord_to_system(tau_applied, f);
    else f = SimTK::Vector(work_.getNU(), 0.0);
    SimTK::Vector_<SimTK::SpatialVec> F;
    gravity_body_forces(F);
    matter_.calcResidualForceIgnoringConstraints(work_, f, F, a, r);
    for (int c = 0; c < n_coordinates(); ++c) tau[c] = r[coord_u_[c]];
}

}  // namespace stsbio
