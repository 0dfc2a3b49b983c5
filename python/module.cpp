// granular_gas._core: the engines in-process for Python (pybind11). The Python package
// (python/granular_gas) wraps it; docs/python.md. A run here is `ENGINE run` (gg::run_scene):
// the same validation, files, output and summary, so its results are the command line's bits.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <csignal>
#include <mutex>
#include <string>
#include <vector>

#include "analysis/cooling_theory.hpp"
#include "analysis/shear_flow.hpp"
#include "analysis/mixture.hpp"
#include "driver.hpp"
#include "edmd/engine.hpp"
#include "error.hpp"
#include "initial_conditions.hpp"
#include "scene.hpp"
#include "signals.hpp"
#include "softdem/engine.hpp"

namespace py = pybind11;

namespace {

const gg::EngineInfo& engine(const std::string& name) {
    if (name == "edmd") return gg::edmd::engine_info();
    if (name == "softdem") return gg::softdem::engine_info();
    throw gg::ConfigError("engine: '" + name + "' is not an engine (the engines are edmd and softdem)");
}

// The run installs its own SIGINT/SIGTERM handlers (a checkpoint, then a clean stop); Python's
// are put back afterwards, and a stop request left over is cleared. Runs may overlap in threads
// (docs/python.md): the handlers belong to all of them, so the first run in saves Python's and the
// last one out restores them and clears the request (issue 34: per-run save and restore left the
// engine's handler installed, deaf Ctrl-C in Python, and a pending stop killed the next run).
class SignalGuard {
public:
    SignalGuard() {
        const std::lock_guard<std::mutex> lock(mutex());
        if (active()++ == 0) {
            for (int k = 0; k < 3; ++k) sigaction(kSignals[k], nullptr, &saved()[k]);
            gg::clear_stop_request();
        }
    }
    ~SignalGuard() {
        const std::lock_guard<std::mutex> lock(mutex());
        if (--active() == 0) {
            for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &saved()[k], nullptr);
            gg::clear_stop_request();
        }
    }
    SignalGuard(const SignalGuard&) = delete;
    SignalGuard& operator=(const SignalGuard&) = delete;

private:
    static constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGXFSZ};
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    static int& active() {
        static int n = 0;
        return n;
    }
    static struct sigaction* saved() {
        static struct sigaction s[3];
        return s;
    }
};

gg::Scene scene_of(const std::string& path, const std::string& text, const std::string& name,
                   const std::vector<std::string>& sets) {
    return path.empty() ? gg::parse_scene(text, name, sets) : gg::load_scene(path, sets);
}

} // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "The granular-gas engines in-process (use the granular_gas package, not this module).";
    static py::exception<gg::ConfigError> config_error(m, "ConfigError", PyExc_ValueError);
    static py::exception<gg::PhysicsError> physics_error(m, "PhysicsError", PyExc_RuntimeError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const gg::ConfigError& e) {
            config_error(e.what());
        } catch (const gg::PhysicsError& e) {
            physics_error(e.what());
        }
    });
    m.def(
        "run",
        [](const std::string& engine_name, const std::string& scene, const std::string& scene_text,
           const std::string& scene_name, const std::vector<std::string>& sets, const std::string& output,
           const std::string& summary, const std::string& checkpoint, const std::string& resume,
           double checkpoint_every, double checkpoint_wall, bool quiet, bool overwrite, int threads) {
            gg::RunOptions o;
            o.scene = scene;
            o.scene_text = scene_text;
            o.scene_name = scene_name;
            o.sets = sets;
            o.output = output;
            o.summary = summary;
            o.checkpoint = checkpoint;
            o.resume = resume;
            o.checkpoint_every = checkpoint_every;
            o.checkpoint_wall = checkpoint_wall;
            o.quiet = quiet;
            o.overwrite = overwrite;
            o.threads = threads;
            const gg::EngineInfo& info = engine(engine_name);
            py::gil_scoped_release release;
            SignalGuard guard;
            return gg::run_scene(o, info);
        },
        py::arg("engine"), py::arg("scene"), py::arg("scene_text"), py::arg("scene_name"), py::arg("sets"),
        py::arg("output"), py::arg("summary"), py::arg("checkpoint"), py::arg("resume"), py::arg("checkpoint_every"),
        py::arg("checkpoint_wall"), py::arg("quiet"), py::arg("overwrite"), py::arg("threads"),
        "Runs a scene as `ENGINE run` does; returns the exit code (the summary file says what happened).");
    m.def(
        "check",
        [](const std::string& engine_name, const std::string& scene, const std::string& scene_text,
           const std::string& scene_name, const std::vector<std::string>& sets) {
            const gg::EngineInfo& info = engine(engine_name);
            const gg::Scene s = scene_of(scene, scene_text, scene_name, sets);
            info.validate(s);
            gg::validate_placement(s);
            py::dict out;
            out["resolved"] = s.resolved_toml();
            out["derived"] = s.derived_report();
            out["engine"] = info.describe(s);
            out["warnings"] = info.warnings ? info.warnings(s) : std::vector<std::string>{};
            return out;
        },
        py::arg("engine"), py::arg("scene"), py::arg("scene_text"), py::arg("scene_name"), py::arg("sets"),
        "Validates a scene as `ENGINE check` does; returns the resolved keys, derived quantities and warnings.");
    m.def(
        "theory",
        [](const std::string& scene, const std::string& scene_text, const std::string& scene_name,
           const std::vector<std::string>& sets, const std::vector<double>& times, const std::vector<double>& speeds) {
            const gg::Scene s = scene_of(scene, scene_text, scene_name, sets);
            for (std::size_t k = 0; k < times.size(); ++k)
                if (!(times[k] >= 0.0) || (k > 0 && times[k] < times[k - 1]))
                    throw gg::ConfigError("theory: times must be ascending and >= 0 (s)");
            for (double v : speeds)
                if (!(v >= 0.0)) throw gg::ConfigError("theory: speeds must be >= 0 (m/s)");
            const gg::analysis::CoolingTheory th = gg::analysis::cooling_theory(s);
            py::dict out;
            out["name"] = th.name;
            out["tau"] = th.tau;
            out["tau_asymptotic"] = th.tau_asymptotic;
            out["ratio_asymptotic"] = th.ratio_asymptotic;
            out["tau_viscoelastic"] = th.tau_viscoelastic;
            out["critical_box_size"] = th.critical_box_size;
            // Driven scenes (docs/theory.md 10): the steady state's theory values (absent otherwise).
            if (th.driven) {
                out["noise"] = th.noise;
                out["temperature_steady"] = th.temperature_steady;
                out["a2_steady"] = th.a2_steady;
                out["collision_rate_steady"] = th.collision_rate_steady;
                out["pressure_steady"] = th.pressure_steady;
                out["correlation_time"] = th.correlation_time;
            }
            // Mixtures (theory.md 11): the HCS ratio T_1/T_0 (two species; None with more: Garzo-Dufty, or
            // rough mixtures theory.md 11.6), and
            // per unordered pair (0,0), (0,1), ... the BMCSL contact value and the Enskog collisions per
            // particle per second at T0, and the BMCSL pressure at T0 (Pa).
            if (s.is_mixture()) {
                const double v = s.derived.box_side * s.derived.box_side * s.derived.box_side;
                std::vector<gg::theory::MixtureSpecies> mix;
                for (const auto& sp : s.species) mix.push_back({static_cast<double>(sp.count) / v, sp.diameter, sp.mass});
                const double t0 = s.derived.temperature0;
                std::vector<double> chi, rate;
                for (int i = 0; i < static_cast<int>(mix.size()); ++i)
                    for (int j = i; j < static_cast<int>(mix.size()); ++j) {
                        chi.push_back(gg::theory::bmcsl_contact(mix, i, j));
                        rate.push_back(gg::theory::pair_collision_rate(mix, i, j, chi.back(), t0, t0) * v /
                                       static_cast<double>(s.particles.count));
                    }
                out["temperature_ratio"] = mix.size() == 2 && std::isfinite(s.derived.temperature_ratio)
                                               ? py::object(py::float_(s.derived.temperature_ratio))
                                               : py::object(py::none()); // more species, or viscoelastic (no HCS)
                out["contact_values"] = chi;
                out["pair_collision_rates"] = rate;
                out["pressure_bmcsl"] = gg::theory::bmcsl_pressure(mix, t0);
                // Rough mixtures (theory.md 11.6): each species' HCS T_rot/T_tr (inf where rotation freezes).
                if (s.rough()) out["rotation_ratio"] = s.derived.rotation_ratio;
            }
            // Sheared scenes (theory.md 12.4): the steady uniform shear flow of each level of theory, reduced
            // (a* = gamma/nu0, T/(m sigma^2 gamma^2), eta/eta0, eta sigma/(m gamma), p/(nT), N1/(nT), N2/(nT)) and
            // the SI steady T (J) and eta (Pa s); smooth constant-e spheres with e < 1 (None otherwise).
            if (s.is_sheared()) {
                const bool smooth = !s.rough() && s.contact.restitution < 1.0;
                py::dict sh;
                const double phi = s.box.solid_fraction, e = s.contact.restitution, g = s.shear.rate;
                const double mass = s.particles.mass, sigma = s.particles.diameter;
                for (const auto& st : {gg::analysis::usf_enskog_grad(phi, e), gg::analysis::usf_enskog_ns(phi, e),
                                       gg::analysis::usf_grad_dilute(phi, e)}) {
                    py::dict d;
                    d["theory"] = st.theory;
                    d["reduced_rate"] = st.reduced_rate;
                    d["temperature_scaled"] = st.temperature;
                    d["viscosity_reduced"] = st.viscosity;
                    d["viscosity_scaled"] = st.viscosity_rate;
                    d["pressure_reduced"] = st.pressure;
                    d["n1_reduced"] = st.n1;
                    d["n2_reduced"] = st.n2;
                    d["temperature"] = st.temperature * mass * sigma * sigma * g * g;
                    d["viscosity"] = st.viscosity_rate * mass * g / sigma;
                    const char* key = st.theory.rfind("Enskog-Grad", 0) == 0   ? "enskog_grad"
                                      : st.theory.rfind("Enskog Navier", 0) == 0 ? "navier_stokes"
                                                                                 : "grad_dilute";
                    sh[key] = d;
                }
                sh["enskog_viscosity_elastic"] = gg::analysis::enskog_viscosity(phi, 1.0);
                out["shear"] = smooth ? py::object(sh) : py::object(py::none());
            }
            // The tail f(c) ~ exp(-A c^p) of smooth constant-e spheres (theory.md 10.5; None otherwise).
            out["tail_power"] = th.tail_power > 0 ? py::object(py::float_(th.tail_power)) : py::object(py::none());
            out["tail_coefficient"] =
                th.tail_power > 0 ? py::object(py::float_(th.tail_coefficient)) : py::object(py::none());
            std::vector<double> tr, rot;
            for (const auto& [a, b] : th.energies(times)) {
                tr.push_back(a);
                rot.push_back(b);
            }
            out["kinetic_energy_translational"] = tr;
            out["kinetic_energy_rotational"] = rot;
            out["collisions_per_particle"] = th.collisions_per_particle(times);
            std::vector<double> e;
            for (double v : speeds) e.push_back(s.restitution_at(v));
            out["restitution"] = e;
            return out;
        },
        py::arg("scene"), py::arg("scene_text"), py::arg("scene_name"), py::arg("sets"), py::arg("times"),
        py::arg("speeds"), "The scene's cooling theory at the given times (s) and its restitution at the given impact speeds (m/s).");
    m.def("keys", [] { return gg::scene_keys_markdown(); }, "Every scene key, as a Markdown table.");
}
