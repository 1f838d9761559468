// pybind11 bindings only.  Inputs: C-contiguous float64 arrays (converted if needed);
// outputs: caller-allocated C-contiguous float64 arrays (never converted: a wrong one is a
// TypeError).  Every size is checked here again, so a bad call raises, never crashes.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "shim.hpp"

namespace py = pybind11;
using stsbio::System;
using stsbio::Stepper;

namespace {

using In = py::array_t<double, py::array::c_style | py::array::forcecast>;
using InInt = py::array_t<int, py::array::c_style | py::array::forcecast>;
using Out = py::array_t<double, py::array::c_style>;

const double* in(const In& a, py::ssize_t n, const char* what) {
    if (a.size() != n)
        throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(n) + " values, got " +
                                    std::to_string(a.size()));
    return a.data();
}
const double* in_opt(const std::optional<In>& a, py::ssize_t n, const char* what) {
    return a ? in(*a, n, what) : nullptr;
}
double* out(Out& a, py::ssize_t n, const char* what) {
    if (a.size() != n)
        throw std::invalid_argument(std::string(what) + ": output needs " + std::to_string(n) + " values");
    if (!a.writeable()) throw std::invalid_argument(std::string(what) + ": output not writeable");
    return a.mutable_data();
}
SimTK::Vec3 vec3(const std::vector<double>& v, const char* what) {
    if (v.size() != 3) throw std::invalid_argument(std::string(what) + ": expected 3 numbers");
    return SimTK::Vec3(v[0], v[1], v[2]);
}

void add_path(System& s, const InInt& mobod, const InInt& kind, const In& loc, const InInt& coord,
              const In& range, const InInt& fn, const InInt& fcoord, const In& frame) {
    const py::ssize_t m = mobod.size();
    if (kind.size() != m || loc.size() != 3 * m || coord.size() != m || range.size() != 2 * m ||
        fn.size() != 3 * m || fcoord.size() != 3 * m || frame.size() != 6 * m)
        throw std::invalid_argument("add_path: inconsistent point array sizes");
    std::vector<stsbio::PathPoint> pts(m);
    for (py::ssize_t i = 0; i < m; ++i) {
        stsbio::PathPoint& p = pts[i];
        p.mobod = mobod.data()[i];
        p.kind = kind.data()[i];
        p.location = SimTK::Vec3(loc.data()[3 * i], loc.data()[3 * i + 1], loc.data()[3 * i + 2]);
        p.coord = coord.data()[i];
        p.range_min = range.data()[2 * i];
        p.range_max = range.data()[2 * i + 1];
        for (int a = 0; a < 3; ++a) {
            p.fn[a] = fn.data()[3 * i + a];
            p.fcoord[a] = fcoord.data()[3 * i + a];
        }
        const double* f = frame.data() + 6 * i;
        p.X_BF = SimTK::Transform(
            SimTK::Rotation(SimTK::BodyRotationSequence, f[3], SimTK::XAxis, f[4], SimTK::YAxis, f[5], SimTK::ZAxis),
            SimTK::Vec3(f[0], f[1], f[2]));
    }
    s.add_path(pts);
}

SimTK::Transform transform6(const std::vector<double>& v, const char* what) {
    if (v.size() != 6) throw std::invalid_argument(std::string(what) + ": expected 6 numbers");
    return SimTK::Transform(
        SimTK::Rotation(SimTK::BodyRotationSequence, v[3], SimTK::XAxis, v[4], SimTK::YAxis, v[5], SimTK::ZAxis),
        SimTK::Vec3(v[0], v[1], v[2]));
}

double* buf(Out& a, py::ssize_t n, const char* what) {
    if (a.ndim() < 1 && n != 1) throw std::invalid_argument(std::string(what) + ": needs an array");
    return out(a, n, what);
}

std::unique_ptr<Stepper> make_stepper(System& s, double dt, Out q, Out u, Out tension, Out control, Out genforce,
                                      Out length, Out speed, Out cforce, Out cpoint, Out limit, double t0,
                                      double max_speed, double max_pen, double pen_frac,
                                      std::vector<std::string> coord_names,
                                      std::vector<std::string> contact_names) {
    const py::ssize_t n = s.n_coordinates();
    stsbio::StepperBuffers b;
    b.q = buf(q, n, "q");
    b.u = buf(u, n, "u");
    b.tension = buf(tension, s.n_paths(), "muscle_tension");
    b.control = buf(control, s.n_actuators(), "actuator_control");
    b.genforce = buf(genforce, n, "generalized_force");
    b.path_length = buf(length, s.n_paths(), "path_length");
    b.path_speed = buf(speed, s.n_paths(), "lengthening_speed");
    b.contact_force = buf(cforce, 3 * s.n_contacts(), "contact_force");
    b.contact_point = buf(cpoint, 3 * s.n_contacts(), "contact_point");
    b.limit_force = buf(limit, s.n_limit_forces(), "coordinate_limit_force");
    if (static_cast<py::ssize_t>(coord_names.size()) != n || static_cast<int>(contact_names.size()) != s.n_contacts())
        throw std::invalid_argument("Stepper: wrong number of coordinate or contact names");
    if (!(max_speed > 0) || !(max_pen > 0) || !(pen_frac > 0))
        throw std::invalid_argument("Stepper: max_speed, max_penetration, penetration_fraction must be > 0");
    return std::make_unique<Stepper>(s, dt, b, t0, max_speed, max_pen, pen_frac, std::move(coord_names),
                                     std::move(contact_names));
}

}  // namespace

PYBIND11_MODULE(_shim, m) {
    m.doc() = "stsbio private Simbody shim (arrays in, arrays out)";
#ifdef STSBIO_SIMBODY_ASSERTS
    m.attr("simbody_asserts") = true;
#else
    m.attr("simbody_asserts") = false;
#endif
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const SimTK::Exception::Base& e) {
            PyErr_SetString(PyExc_RuntimeError, (std::string("Simbody: ") + e.what()).c_str());
        }
    });

    py::class_<System>(m, "System")
        .def(py::init<>())
        .def("set_gravity", [](System& s, const std::vector<double>& g) { s.set_gravity(vec3(g, "gravity")); })
        .def("add_function", &System::add_function, py::arg("kind"), py::arg("params"), py::arg("inner") = -1)
        .def("add_body",
             [](System& s, const std::string& type, int parent, double mass, const std::vector<double>& com,
                const std::vector<double>& inertia, const std::vector<double>& X_PF, const std::vector<double>& X_BM,
                const std::vector<int>& coords, const std::vector<double>& axes, const std::vector<int>& axis_fn,
                const std::vector<std::vector<int>>& axis_args) {
                 return s.add_body(type, parent, mass, vec3(com, "mass_center"), inertia, X_PF, X_BM, coords, axes,
                                   axis_fn, axis_args);
             })
        .def("add_coupler", &System::add_coupler)
        .def("add_marker", [](System& s, int body, const std::vector<double>& loc) {
            return s.add_marker(body, vec3(loc, "marker location"));
        })
        .def("add_path", &add_path)
        .def("add_lock", &System::add_lock)
        .def("add_limit_force",
             [](System& s, int coord, double qup, double qlow, double Kup, double Klow, double damp,
                double w_trans, bool enabled) {
                 stsbio::LimitForce f;
                 f.coord = coord; f.qup = qup; f.qlow = qlow; f.Kup = Kup; f.Klow = Klow; f.damp = damp;
                 f.w_trans = w_trans; f.enabled = enabled;
                 return s.add_limit_force(f);
             })
        .def("add_actuator",
             [](System& s, int coord, double optimal_force, double min_control, double max_control, bool enabled) {
                 stsbio::Actuator a;
                 a.coord = coord; a.optimal_force = optimal_force; a.min_control = min_control;
                 a.max_control = max_control; a.enabled = enabled;
                 return s.add_actuator(a);
             })
        .def("add_contact_geometry",
             [](System& s, int kind, int body, const std::vector<double>& X6, double radius, double half_length,
                const std::vector<double>& half_dims) {
                 stsbio::ContactGeom g;
                 g.kind = kind; g.mobod = body; g.X_BG = transform6(X6, "contact geometry pose");
                 g.radius = radius; g.half_length = half_length; g.half_dims = vec3(half_dims, "half_dimensions");
                 return s.add_contact_geometry(g);
             })
        .def("add_contact_pair",
             [](System& s, int model, int a, int b, double stiffness, double dissipation, double us, double ud,
                double uv, double vt, double cf, double bd, double bv, bool enabled) {
                 stsbio::ContactPair p;
                 p.model = model; p.a = a; p.b = b; p.stiffness = stiffness; p.dissipation = dissipation;
                 p.us = us; p.ud = ud; p.uv = uv; p.vt = vt; p.cf = cf; p.bd = bd; p.bv = bv; p.enabled = enabled;
                 return s.add_contact_pair(p);
             })
        .def("set_path_enabled", &System::set_path_enabled)
        .def("set_engine_options", &System::set_engine_options, py::arg("native_custom_joints"),
             py::arg("mobilizer_locks"), py::arg("contact_broadphase") = true,
             py::arg("direct_couplers") = true)
        .def("finalize", &System::finalize)
        .def_property_readonly("n_limit_forces", &System::n_limit_forces)
        .def_property_readonly("n_actuators", &System::n_actuators)
        .def_property_readonly("n_contacts", &System::n_contacts)
        .def_property_readonly("n_coordinates", &System::n_coordinates)
        .def_property_readonly("n_bodies", &System::n_bodies)
        .def_property_readonly("n_markers", &System::n_markers)
        .def_property_readonly("n_paths", &System::n_paths)
        .def_property_readonly("nq", &System::nq)
        .def_property_readonly("coordinate_q_index", &System::coordinate_q_index)
        .def_property_readonly("coordinate_u_index", &System::coordinate_u_index)
        .def_property_readonly("total_mass", &System::total_mass)
        .def_property_readonly("mobilizer_types", &System::mobilizer_types)
        .def("satisfy_couplers",
             [](System& s, Out q, Out u) {
                 const auto n = s.n_coordinates();
                 s.satisfy_couplers(out(q, n, "q"), out(u, n, "u"));
             },
             py::arg("q").noconvert(), py::arg("u").noconvert())
        .def("center_of_mass",
             [](System& s, const In& q, Out o) { s.center_of_mass(in(q, s.n_coordinates(), "q"), out(o, 3, "com")); },
             py::arg("q"), py::arg("out").noconvert())
        .def("center_of_mass_velocity",
             [](System& s, const In& q, const In& u, Out o) {
                 const auto n = s.n_coordinates();
                 s.center_of_mass_velocity(in(q, n, "q"), in(u, n, "u"), out(o, 3, "com velocity"));
             },
             py::arg("q"), py::arg("u"), py::arg("out").noconvert())
        .def("station_positions",
             [](System& s, const In& q, const InInt& bodies, const In& pts, Out o) {
                 const auto k = bodies.size();
                 s.station_positions(in(q, s.n_coordinates(), "q"), bodies.data(), in(pts, 3 * k, "points"),
                                     static_cast<int>(k), out(o, 3 * k, "stations"));
             },
             py::arg("q"), py::arg("bodies"), py::arg("points"), py::arg("out").noconvert())
        .def("station_velocities",
             [](System& s, const In& q, const In& u, const InInt& bodies, const In& pts, Out o) {
                 const auto k = bodies.size();
                 const auto n = s.n_coordinates();
                 s.station_velocities(in(q, n, "q"), in(u, n, "u"), bodies.data(), in(pts, 3 * k, "points"),
                                      static_cast<int>(k), out(o, 3 * k, "station velocities"));
             },
             py::arg("q"), py::arg("u"), py::arg("bodies"), py::arg("points"), py::arg("out").noconvert())
        .def("marker_positions",
             [](System& s, const In& q, Out o) {
                 s.marker_positions(in(q, s.n_coordinates(), "q"), out(o, 3 * s.n_markers(), "markers"));
             },
             py::arg("q"), py::arg("out").noconvert())
        .def("marker_jacobian",
             [](System& s, const In& q, Out o, bool chain_couplers) {
                 const auto n = s.n_coordinates();
                 s.marker_jacobian(in(q, n, "q"), out(o, 3 * s.n_markers() * n, "marker jacobian"), chain_couplers);
             },
             py::arg("q"), py::arg("out").noconvert(), py::arg("chain_couplers") = false)
        .def("body_transforms",
             [](System& s, const In& q, Out o) {
                 s.body_transforms(in(q, s.n_coordinates(), "q"), out(o, 12 * s.n_bodies(), "transforms"));
             },
             py::arg("q"), py::arg("out").noconvert())
        .def("mass_matrix",
             [](System& s, const In& q, Out o) {
                 const auto n = s.n_coordinates();
                 s.mass_matrix(in(q, n, "q"), out(o, n * n, "mass matrix"));
             },
             py::arg("q"), py::arg("out").noconvert())
        .def("forward_dynamics",
             [](System& s, const In& q, const In& u, double t, const std::optional<In>& tau, Out o) {
                 const auto n = s.n_coordinates();
                 s.forward_dynamics(in(q, n, "q"), in(u, n, "u"), t, in_opt(tau, n, "tau"), out(o, n, "udot"));
             },
             py::arg("q"), py::arg("u"), py::arg("t"), py::arg("tau").none(true), py::arg("out").noconvert())
        .def("inverse_dynamics",
             [](System& s, const In& q, const In& u, double t, const In& udot, const std::optional<In>& tau, Out o) {
                 const auto n = s.n_coordinates();
                 s.inverse_dynamics(in(q, n, "q"), in(u, n, "u"), t, in(udot, n, "udot"), in_opt(tau, n, "tau"),
                                    out(o, n, "tau"));
             },
             py::arg("q"), py::arg("u"), py::arg("t"), py::arg("udot"), py::arg("tau").none(true),
             py::arg("out").noconvert())
        .def("reaction_forces",
             [](System& s, const In& q, const In& u, double t, const In& udot, Out o) {
                 const auto n = s.n_coordinates();
                 s.reaction_forces(in(q, n, "q"), in(u, n, "u"), t, in(udot, n, "udot"),
                                   out(o, 6 * (s.n_bodies() - 1), "reactions"));
             },
             py::arg("q"), py::arg("u"), py::arg("t"), py::arg("udot"), py::arg("out").noconvert())
        .def("path_lengths",
             [](System& s, const In& q, Out o) { s.path_lengths(in(q, s.n_coordinates(), "q"), out(o, s.n_paths(), "lengths")); },
             py::arg("q"), py::arg("out").noconvert())
        .def("lengthening_speeds",
             [](System& s, const In& q, const In& u, Out o) {
                 const auto n = s.n_coordinates();
                 s.lengthening_speeds(in(q, n, "q"), in(u, n, "u"), out(o, s.n_paths(), "speeds"));
             },
             py::arg("q"), py::arg("u"), py::arg("out").noconvert())
        .def("moment_arms",
             [](System& s, const In& q, Out o) {
                 const auto n = s.n_coordinates();
                 s.moment_arms(in(q, n, "q"), out(o, s.n_paths() * n, "moment arms"));
             },
             py::arg("q"), py::arg("out").noconvert());

    py::class_<Stepper>(m, "Stepper")
        .def(py::init(&make_stepper), py::arg("system"), py::arg("dt"), py::arg("q").noconvert(),
             py::arg("u").noconvert(), py::arg("tension").noconvert(), py::arg("control").noconvert(),
             py::arg("genforce").noconvert(), py::arg("length").noconvert(), py::arg("speed").noconvert(),
             py::arg("contact_force").noconvert(), py::arg("contact_point").noconvert(),
             py::arg("limit_force").noconvert(), py::arg("t0"), py::arg("max_speed"), py::arg("max_penetration"),
             py::arg("penetration_fraction"), py::arg("coordinate_names"), py::arg("contact_names"),
             py::keep_alive<1, 2>(), py::keep_alive<1, 4>(), py::keep_alive<1, 5>(), py::keep_alive<1, 6>(),
             py::keep_alive<1, 7>(), py::keep_alive<1, 8>(), py::keep_alive<1, 9>(), py::keep_alive<1, 10>(),
             py::keep_alive<1, 11>(), py::keep_alive<1, 12>(), py::keep_alive<1, 13>())
        .def("step", &Stepper::step, py::arg("t"))
        .def("step_n", &Stepper::step_n, py::arg("n"), py::arg("t"),
             py::call_guard<py::gil_scoped_release>())
        .def("refresh", &Stepper::refresh, py::arg("t"))
        .def("joint_reactions",
             [](Stepper& st, double t, Out o) {
                 return st.joint_reactions(t, out(o, 6 * (st.n_bodies() - 1), "reactions"));
             },
             py::arg("t"), py::arg("out").noconvert())
        .def_property_readonly("time", &Stepper::time)
        .def_property_readonly("dt", &Stepper::dt)
        .def_property_readonly("message", &Stepper::message);
    m.def("simbody_seconds_per_step",
          [](System& s, const In& q, const In& u, double dt, int n, bool with_locks, int mode) {
              const auto nc = s.n_coordinates();
              return stsbio::simbody_seconds_per_step(s, in(q, nc, "q"), in(u, nc, "u"), dt, n, with_locks, mode);
          },
          py::arg("system"), py::arg("q"), py::arg("u"), py::arg("dt"), py::arg("n"), py::arg("with_locks") = true,
          py::arg("mode") = 0);
}
