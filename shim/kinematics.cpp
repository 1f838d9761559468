// Position and velocity kinematics: mass center, stations, markers (and their Jacobian), body poses.
#include "shim.hpp"

#include <algorithm>

namespace stsbio {
namespace {
inline void put3(double* out, const SimTK::Vec3& v) { out[0] = v[0]; out[1] = v[1]; out[2] = v[2]; }
}  // namespace

void System::center_of_mass(const double* q, double* out3) {
    load(q, nullptr, work_.getTime());
    system_.realize(work_, SimTK::Stage::Position);
    put3(out3, matter_.calcSystemMassCenterLocationInGround(work_));
}

void System::center_of_mass_velocity(const double* q, const double* u, double* out3) {
    load(q, u, work_.getTime());
    system_.realize(work_, SimTK::Stage::Velocity);
    put3(out3, matter_.calcSystemMassCenterVelocityInGround(work_));
}

void System::station_positions(const double* q, const int* bodies, const double* pts, int k, double* out) {
    load(q, nullptr, work_.getTime());
    system_.realize(work_, SimTK::Stage::Position);
    const int nb = matter_.getNumBodies();
    for (int i = 0; i < k; ++i) {
        if (bodies[i] < 0 || bodies[i] >= nb) throw std::invalid_argument("body index out of range");
        const auto& m = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(bodies[i]));
        put3(out + 3 * i, m.findStationLocationInGround(work_, SimTK::Vec3(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2])));
    }
}

void System::station_velocities(const double* q, const double* u, const int* bodies, const double* pts,
                                int k, double* out) {
    load(q, u, work_.getTime());
    system_.realize(work_, SimTK::Stage::Velocity);
    const int nb = matter_.getNumBodies();
    for (int i = 0; i < k; ++i) {
        if (bodies[i] < 0 || bodies[i] >= nb) throw std::invalid_argument("body index out of range");
        const auto& m = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(bodies[i]));
        put3(out + 3 * i, m.findStationVelocityInGround(work_, SimTK::Vec3(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2])));
    }
}

void System::marker_positions(const double* q, double* out) {
    load(q, nullptr, work_.getTime());
    system_.realize(work_, SimTK::Stage::Position);
    for (size_t i = 0; i < markers_.size(); ++i) {
        const auto& m = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(markers_[i].first));
        put3(out + 3 * i, m.findStationLocationInGround(work_, markers_[i].second));
    }
}

void System::body_transforms(const double* q, double* out) {
    load(q, nullptr, work_.getTime());
    system_.realize(work_, SimTK::Stage::Position);
    for (int b = 0; b < matter_.getNumBodies(); ++b) {
        const SimTK::Transform& X = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(b)).getBodyTransform(work_);
        double* o = out + 12 * b;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) o[3 * r + c] = X.R().asMat33()(r, c);
        put3(o + 9, X.p());
    }
}

}  // namespace stsbio

namespace stsbio {

// d(marker position)/dq, (3 n_markers, n_coordinates) row-major, coordinate order.
// Column c holds the marker velocities for qdot = e_(q slot of c): u = N^-1 qdot (u = qdot
// for every mobilizer whose speeds are its coordinate rates: CustomJoint, Pin, Slider,
// Gimbal, ...; Euler-angle Ball/Free rotations map through N^-1), then Simbody's
// multiplyByStationJacobian on all marker stations at once.  Coordinates are treated as
// independent (the partials of marker_positions).  chain_couplers: the total derivative
// along the couplers instead (each coupled coordinate follows its independent one:
// dq_dep = f'(q_ind) dq_ind, chains included); the coupled coordinates' columns are then 0.
void System::marker_jacobian(const double* q, double* out, bool chain_couplers) {
    load(q, nullptr, work_.getTime());
    system_.realize(work_, SimTK::Stage::Position);
    const int n = n_coordinates(), nm = n_markers();
    const int rows = 3 * nm;
    SimTK::Array_<SimTK::MobilizedBodyIndex> bodies(nm);
    SimTK::Array_<SimTK::Vec3> stations(nm);
    for (int i = 0; i < nm; ++i) {
        bodies[i] = SimTK::MobilizedBodyIndex(markers_[i].first);
        stations[i] = markers_[i].second;
    }
    SimTK::Vector qdot(work_.getNQ(), 0.0), u(work_.getNU(), 0.0);
    SimTK::Vector_<SimTK::Vec3> JSu(nm);
    std::vector<double> J(static_cast<size_t>(rows) * n);  // partials, (rows, n)
    for (int c = 0; c < n; ++c) {
        qdot[coord_q_[c]] = 1.0;
        matter_.multiplyByNInv(work_, false, qdot, u);
        qdot[coord_q_[c]] = 0.0;
        matter_.multiplyByStationJacobian(work_, bodies, stations, u, JSu);
        for (int i = 0; i < nm; ++i)
            for (int a = 0; a < 3; ++a) J[(3 * i + a) * n + c] = JSu[i][a];
    }
    if (!chain_couplers || couplers_.empty()) {
        std::copy(J.begin(), J.end(), out);
        return;
    }
    // D = dq/dq_free (n x n): identity rows for free coordinates, f' * D[ind] for coupled
    // ones, settled over as many passes as satisfy_couplers makes.
    std::vector<double> D(static_cast<size_t>(n) * n, 0.0);
    for (int c = 0; c < n; ++c) D[c * n + c] = 1.0;
    for (size_t pass = 0; pass <= couplers_.size(); ++pass)
        for (size_t k = 0; k < couplers_.size(); ++k) {
            const Coupler& cp = couplers_[k];
            const double d = coupler_fns_[k]->deriv(q[cp.independent], 1);
            for (int j = 0; j < n; ++j) D[cp.dependent * n + j] = d * D[cp.independent * n + j];
        }
    for (int r = 0; r < rows; ++r)
        for (int j = 0; j < n; ++j) {
            double s = 0;
            for (int c = 0; c < n; ++c) s += J[r * n + c] * D[c * n + j];
            out[r * n + j] = s;
        }
}

}  // namespace stsbio
