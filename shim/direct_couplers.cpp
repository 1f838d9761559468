// Coordinate couplers solved by the Stepper itself instead of by Simbody's constraint
// machinery (same equations, fewer tree sweeps).
//
// A coupler q_d = f(q_i) holds at the acceleration level as
//     udot_d - f'(q_i) udot_i - f''(q_i) u_i^2 = 0,     i.e.  G_j udot = f'' u_i^2
// with the row G_j = e_d - f' e_i.  Its constraint force is the generalized force G_j^T λ_j,
// so with the couplers' Simbody constraints disabled and udot0 the tree's accelerations
// under every applied force (locked mobilizers stay prescribed),
//     udot = udot0 + Σ_k R_k λ_k,   R_k = M^-1 G_k^T   (multiplyByMInv: locks respected)
//     Σ_k (G_j R_k) λ_k = f''_j u_i^2 - G_j udot0       (one small dense solve).
// This is what Simbody's loop forward dynamics computes, but each column costs one M^-1
// sweep pair here instead of G^T, M^-1 and G through the generic constraint interface.
// M^-1 knows locked mobilizers but not other constraints, so System::finalize leaves the
// couplers to Simbody when the system has ConstantSpeed locks or a coupler touches a lock.
#include "shim.hpp"

#include <cmath>
#include <stdexcept>

namespace stsbio {

void Stepper::realize_udot() {
    sys_.system_.realize(s_, SimTK::Stage::Acceleration);
    udot_ = s_.getUDot();
    const int nc = static_cast<int>(direct_.size());
    if (nc == 0) return;
    const SimTK::Vector& Q = s_.getQ();
    const SimTK::Vector& U = s_.getU();
    for (int j = 0; j < nc; ++j) {
        const Coupler& k = sys_.couplers_[direct_[j]];
        const ScalarFunction* f = sys_.coupler_fns_[direct_[j]].get();
        const int ui = sys_.coord_u_[k.independent], ud = sys_.coord_u_[k.dependent];
        const double x = Q[sys_.coord_q_[k.independent]];
        const double d1 = f->deriv(x, 1), d2 = f->deriv(x, 2);
        d1_[j] = d1;
        rhs_[j] = d2 * U[ui] * U[ui] - (udot_[ud] - d1 * udot_[ui]);
        g_ = 0;
        g_[ud] = 1;
        g_[ui] -= d1;
        sys_.matter_.multiplyByMInv(s_, g_, R_[j]);
    }
    for (int j = 0; j < nc; ++j) {
        const Coupler& k = sys_.couplers_[direct_[j]];
        const int ui = sys_.coord_u_[k.independent], ud = sys_.coord_u_[k.dependent];
        for (int c = 0; c < nc; ++c) A_[j * nc + c] = R_[c][ud] - d1_[j] * R_[c][ui];
    }
    // Gaussian elimination with partial pivoting (nc is 2 for a model with two patellae)
    for (int c = 0; c < nc; ++c) {
        int p = c;
        for (int r = c + 1; r < nc; ++r)
            if (std::fabs(A_[r * nc + c]) > std::fabs(A_[p * nc + c])) p = r;
        if (!(std::fabs(A_[p * nc + c]) > 1e-300))
            throw std::runtime_error("coordinate couplers: singular constraint matrix");
        if (p != c) {
            for (int m = 0; m < nc; ++m) std::swap(A_[c * nc + m], A_[p * nc + m]);
            std::swap(rhs_[c], rhs_[p]);
        }
        for (int r = c + 1; r < nc; ++r) {
            const double w = A_[r * nc + c] / A_[c * nc + c];
            for (int m = c; m < nc; ++m) A_[r * nc + m] -= w * A_[c * nc + m];
            rhs_[r] -= w * rhs_[c];
        }
    }
    for (int c = nc - 1; c >= 0; --c) {
        double v = rhs_[c];
        for (int m = c + 1; m < nc; ++m) v -= A_[c * nc + m] * rhs_[m];
        rhs_[c] = v / A_[c * nc + c];  // rhs_ now holds λ
    }
    const int nu = udot_.size();
    for (int c = 0; c < nc; ++c) {
        const SimTK::Vector& r = R_[c];
        for (int i = 0; i < nu; ++i) udot_[i] += rhs_[c] * r[i];  // no temporary Vector
    }
}

}  // namespace stsbio
