#include "observers/observers.hpp"

#include <cmath>

#include "analysis/theory.hpp"
#include "particle_state.hpp"

namespace gg::observers {
namespace {

class Energy final : public Observer {
public:
    explicit Energy(const Scene& s)
        : units_(s.units()), n_(static_cast<double>(s.particles.count)), driven_(s.is_driven()) {}
    std::string_view name() const override { return "energy"; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        Vec3 mean{};
        for (const auto& v : c.velocity) mean += v;
        mean *= 1.0 / n_;
        double sum2 = 0.0, sum4 = 0.0, sum6 = 0.0, raw2 = 0.0;
        for (const auto& v : c.velocity) {
            const double u2 = norm2(v - mean);
            sum2 += u2;
            sum4 += u2 * u2;
            if (driven_) sum6 += u2 * u2 * u2;
            raw2 += norm2(v);
        }
        if (!c.lab_velocity.empty()) { // sheared: the energies in the box frame, which the balance closes
            raw2 = 0.0;
            for (const auto& v : c.lab_velocity) raw2 += norm2(v);
        }
        double rot2 = 0.0;
        for (const auto& w : c.angular_velocity) rot2 += norm2(w);
        const double e_unit = units_.energy();
        const double e_tr = 0.5 * raw2 * e_unit;
        const double e_rot = 0.5 * ParticleState::kInertia * rot2 * e_unit;
        const double t_tr = sum2 / (3.0 * n_) * e_unit;
        const double t_rot = ParticleState::kInertia * rot2 / (3.0 * n_) * e_unit;
        const double a2 = sum2 > 0.0 ? 0.6 * (sum4 / n_) / ((sum2 / n_) * (sum2 / n_)) - 1.0 : 0.0;
        const double t = c.time * units_.time();
        const double diss = c.counters.dissipated_energy * e_unit;
        sink.scalar("kinetic_energy_translational", c.step, t, e_tr, "J");
        sink.scalar("kinetic_energy_rotational", c.step, t, e_rot, "J");
        sink.scalar("kinetic_energy_total", c.step, t, e_tr + e_rot, "J");
        sink.scalar("temperature_translational", c.step, t, t_tr, "J");
        sink.scalar("temperature_rotational", c.step, t, t_rot, "J");
        sink.scalar("dissipated_energy", c.step, t, diss, "J");
        const double stored = c.counters.contact_energy * e_unit;
        sink.scalar("contact_energy", c.step, t, stored, "J");
        const double injected = c.counters.injected_energy * e_unit; // 0 without a thermostat or shear
        sink.scalar("energy_balance", c.step, t, e_tr + e_rot + stored + diss - injected, "J");
        sink.scalar("sonine_a2", c.step, t, a2, "");
        if (driven_) {
            // <v^6>/<v^2>^3 = (35/9)(1 + 3 a2 - a3) (Sonine expansion, docs/theory.md 10).
            const double m2 = sum2 / n_;
            const double a3 = sum2 > 0.0 ? 1.0 + 3.0 * a2 - (9.0 / 35.0) * (sum6 / n_) / (m2 * m2 * m2) : 0.0;
            sink.scalar("sonine_a3", c.step, t, a3, "");
            sink.scalar("injected_energy", c.step, t, injected, "J");
        }
    }

private:
    Units units_;
    double n_;
    bool driven_;
};

class Collisions final : public Observer {
public:
    explicit Collisions(const Scene& s)
        : units_(s.units()), n_(static_cast<double>(s.particles.count)),
          nu_(s.box.solid_fraction) {}
    std::string_view name() const override { return "collisions"; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        const double t = c.time * units_.time();
        const auto coll = static_cast<double>(c.counters.collisions);
        sink.scalar("collisions", c.step, t, coll, "");
        sink.scalar("collisions_per_particle", c.step, t, 2.0 * coll / n_, "");
        double sum2 = 0.0;
        for (const auto& v : c.velocity) sum2 += norm2(v);
        const double sqrt_temp = std::sqrt(sum2 / (3.0 * n_));
        double rate = 0.0, ratio = 0.0;
        if (c.interval > 0.0) {
            rate = 2.0 * (coll - last_) / (n_ * c.interval); // reduced, per particle
            // The Enskog rate is linear in sqrt(T): use its mean over the interval.
            const double s = 0.5 * (sqrt_temp + last_sqrt_temp_);
            const double enskog = theory::enskog_rate(nu_, 1.0, 1.0, s * s);
            ratio = enskog > 0.0 ? rate / enskog : 0.0;
        }
        last_sqrt_temp_ = sqrt_temp;
        sink.scalar("collision_rate", c.step, t, rate / units_.time(), "s-1");
        sink.scalar("collision_rate_enskog_ratio", c.step, t, ratio, "");
        last_ = coll;
    }
    void save(CheckpointWriter& w) const override {
        w.put("observer.collisions.last", last_);
        w.put("observer.collisions.last_sqrt_temp", last_sqrt_temp_);
    }
    void load(const CheckpointReader& r) override {
        last_ = r.get<double>("observer.collisions.last");
        last_sqrt_temp_ = r.get<double>("observer.collisions.last_sqrt_temp");
    }

private:
    Units units_;
    double n_, nu_, last_ = 0.0, last_sqrt_temp_ = 0.0;
};

} // namespace

// Mixtures get their own observers (mixture.cpp): the choice is made here, once per run.
std::unique_ptr<Observer> make_energy(const Scene& s) {
    if (s.is_mixture()) return make_mixture_energy(s);
    return std::make_unique<Energy>(s);
}
std::unique_ptr<Observer> make_collisions(const Scene& s) {
    if (s.is_mixture()) return make_mixture_collisions(s);
    return std::make_unique<Collisions>(s);
}

} // namespace gg::observers
