#pragma once
// The time-stepping loop. kFriction = false compiles without angular velocities, torques and
// tangential history. Reduced units: sigma = m = 1, I = 1/10, velocities in v0.
//
// Step (velocity Verlet): v += F dt/2m, w += T dt/2I; x += v dt; rebuild the Verlet list if any
// particle moved more than skin/2 since the last build; forces; v += F dt/2m, w += T dt/2I.
// Sampling at a time inside a step interpolates linearly between the states at the ends of
// that step, so sampling never changes the trajectory and both engines sample at the same times.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <fmt/format.h>
#include <type_traits>
#if defined(_OPENMP)
#include <omp.h>
#endif

#include "box.hpp"
#include "cell_list.hpp"
#include "contact_model.hpp"
#include "engine.hpp"
#include "error.hpp"
#include "forcing.hpp"
#include "progress.hpp"
#include "io/checkpoint.hpp"
#include "lees_edwards.hpp"
#include "renumbering.hpp"
#include "neighbor_list.hpp"
#include "sizes.hpp"

namespace gg::softdem {

struct NoHistory {};

/// What a sheared loop tallies (Boundary = LeesEdwards; theory.md 12): the contact stress sum
/// dt sum r_ij (x) F_i since the last sample (row-major xx, xy, xz, yx, ...), the work of the
/// sliding boundaries (the energy it gave the gas), the image offset of the current step and the
/// drifts since the last list build.
struct ShearTally {
    std::array<double, 9> stress{};
    double work = 0.0, offset = 0.0;
    std::uint64_t since_build = 0;
};
struct NoShearTally {};

template <bool kFriction, class Normal = WaltonBraun, class Tangential = CundallStrack, class Forcing = NoForcing,
          class Sizes = EqualSpheres, class Boundary = Periodic>
class Loop final : public Simulation {
    static_assert(!Boundary::kActive || (!Forcing::kActive && !Sizes::kActive && !Normal::kRate),
                  "shear: Walton-Braun (and Cundall-Strack) spheres of one size, no thermostat");
    static_assert(!Sizes::kActive || (!Forcing::kActive && ((std::is_same_v<Normal, WaltonBraun> &&
                                                              std::is_same_v<Tangential, CundallStrack>) ||
                                                             (std::is_same_v<Normal, HertzViscoelastic> && !kFriction))),
                  "mixtures: Walton-Braun (and Cundall-Strack) or smooth viscoelastic spheres cooling freely");
    struct History {
        NormalHistory normal;
        [[no_unique_address]] std::conditional_t<kFriction, typename Tangential::History, NoHistory> tangential;
    };

public:
    Loop(const Scene& sc, ParticleState st, const ContactModelOf<Normal, Tangential>& model, double dt, double skin, double max_overlap,
         double tc_si, double dt_si, int threads = 1, Forcing forcing = {}, Sizes sizes = {}, Boundary boundary = {})
        : model_(model), forcing_(std::move(forcing)), sizes_(std::move(sizes)), boundary_(boundary), dt_(dt), skin_(std::abs(skin)), max_overlap_(max_overlap), tc_si_(tc_si), dt_si_(dt_si),
          n_(st.size()), box_{st.box_side}, list_(st.box_side, reach() + std::abs(skin), st.size()),
          adaptive_(skin < 0), max_skin_(std::abs(skin)), threads_(std::max(1, threads)) {
        v0_si_ = sc.initial.velocity_std;
        x_ = std::move(st.position);
        v_ = std::move(st.velocity);
        image_ = std::move(st.image);
        if constexpr (kFriction) {
            w_ = std::move(st.angular_velocity);
            if (w_.size() != n_) w_.assign(n_, Vec3{});
            torque_.assign(n_, Vec3{});
        } else {
            fixed_spin_ = std::move(st.angular_velocity);
        }
        f_.assign(n_, Vec3{});
        is_forced_.assign(n_, 0);
        id_.resize(n_);
        for (std::size_t i = 0; i < n_; ++i) id_[i] = static_cast<int>(i);
        if (n_ >= kReorderThreshold) renumber();
        double vmax2 = 0.0;
        for (const auto& v : v_) vmax2 = std::max(vmax2, norm2(v));
        step_drift_ = std::sqrt(vmax2) * dt_;
        rebuild(false);
        compute_forces();
        energy0_ = kinetic() + stats_.contact_energy;
        tr0_ = translational();
    }

    void advance_steps(std::uint64_t k) override {
        if (k > 0) advance(k, [] { return false; });
    }
    double time() const override { return static_cast<double>(stats_.steps) * dt_; }
    double time_step() const override { return dt_; }
    const Stats& stats() const override { return stats_; }
    double injected_energy() const override {
        if constexpr (Forcing::kActive) return forcing_.injected;
        else if constexpr (Boundary::kActive) return shear_.work;
        else return 0.0;
    }
    ParticleState state() const override {
        ParticleState s;
        s.box_side = box_.side;
        s.position = by_id(x_);
        s.velocity = by_id(v_);
        s.image = by_id(image_);
        s.angular_velocity = by_id(spins());
        if constexpr (Sizes::kActive) {
            s.diameter.resize(n_);
            s.mass.resize(n_);
            for (std::size_t i = 0; i < n_; ++i) s.diameter[i] = sizes_.user_diameter(i), s.mass[i] = sizes_.user_mass(i);
        }
        return s;
    }

    void run(RunSetup& setup) override {
        const Scene& sc = setup.scene;
        const Units u = sc.units();
        const bool by_duration = sc.run.collisions_per_particle <= 0 && sc.run.energy_ratio <= 0;
        const double t_stop = by_duration ? u.to_reduced_time(sc.run.duration) : std::numeric_limits<double>::infinity();
        const double contact_stop = sc.run.collisions_per_particle > 0
                                        ? sc.run.collisions_per_particle * 0.5 * static_cast<double>(n_)
                                        : std::numeric_limits<double>::infinity();
        const double e_stop = sc.run.energy_ratio > 0 ? sc.run.energy_ratio * tr0_ : -1.0;
        auto publish = [&](double t) {
            setup.result.steps = stats_.steps;
            setup.result.events = stats_.steps;
            setup.result.collisions = stats_.contacts;
            setup.result.t_end = u.to_si_time(t);
        };
        if (setup.resume) load(*setup.resume);
        else sample_now(setup, 0.0, x_, v_, spins(), false); // the sample at t = 0
        double t_end = -1;
        try {
            while (t_end < 0) {
                const double t0 = time();
                // Is a sample or the end inside the step that starts at step index s?
                auto due_at = [&](std::uint64_t s) {
                    const double ts = static_cast<double>(s) * dt_;
                    return setup.sampler.next_time() <= ts + dt_ || t_stop <= ts + dt_;
                };
                const bool due = due_at(stats_.steps);
                if (due) {
                    prev_x_ = x_;
                    prev_v_ = v_;
                    prev_img_ = image_;
                    if constexpr (kFriction) prev_w_ = w_;
                    advance(1, [] { return false; });
                } else {
                    // The steps up to the next sample or the next multiple of 64 (where the
                    // checks below run) go in one call, which fuses their kicks.
                    std::uint64_t k = 1;
                    while (((stats_.steps + k) & 63) != 0 && !due_at(stats_.steps + k)) ++k;
                    advance(k, [&] { return static_cast<double>(stats_.contacts) >= contact_stop; });
                }
                const double t1 = time();
                if (due) {
                    while (setup.sampler.next_time() <= std::min(t1, t_stop)) interpolate_sample(setup, t0, setup.sampler.next_time());
                    if (t_stop <= t1) {
                        t_end = t_stop;
                        if (setup.sampler.last_time() < t_stop) interpolate_sample(setup, t0, t_stop, true);
                    }
                }
                if (t_end < 0 && (static_cast<double>(stats_.contacts) >= contact_stop ||
                                  (e_stop > 0 && (stats_.steps & 63) == 0 && translational() < e_stop))) {
                    t_end = t1;
                    sample_now(setup, t1, x_, v_, spins(), true);
                }
                if ((stats_.steps & 1023) == 0 && setup.checkpointer && setup.checkpointer->due(t1))
                    setup.checkpointer->write(t1, [&](CheckpointWriter& w) { save(w); });
                if ((stats_.steps & 1023) == 0) {
                    check_energy();
                    publish(t1);
                    double frac;
                    if (by_duration) {
                        frac = t1 / t_stop;
                    } else if (e_stop > 0) {
                        frac = std::log(tr0_ / translational()) / std::log(tr0_ / e_stop);
                    } else { // steps, not collisions, cost: the fraction of the time the count will take
                        const auto c = static_cast<double>(stats_.contacts);
                        frac = collision_stop_fraction(t1, c, (c - eta_contacts_) / std::max(t1 - eta_time_, 1e-300),
                                                       contact_stop);
                        eta_contacts_ = c;
                        eta_time_ = t1;
                    }
                    setup.progress.update(u.to_si_time(t1), stats_.steps, translational() / tr0_,
                                          std::clamp(frac, 0.0, 1.0));
                }
            }
        } catch (const Error&) {
            publish(time());
            throw;
        }
        publish(t_end);
    }

    /// The complete dynamic state, for bit-identical continuation.
    void save(CheckpointWriter& w) const override {
        w.put_vector("softdem.x", x_);
        w.put_vector("softdem.v", v_);
        w.put_vector("softdem.w", w_);
        w.put_vector("softdem.f", f_);
        w.put_vector("softdem.torque", torque_);
        w.put_vector("softdem.fixed_spin", fixed_spin_);
        w.put_vector("softdem.image", image_);
        w.put_vector("softdem.id", id_);
        w.put_vector("softdem.list.start", list_.start());
        w.put_vector("softdem.list.partners", list_.partners());
        w.put_vector("softdem.list.history", list_.history());
        const double scalars[] = {energy0_, tr0_, virial_interval_, step_max_overlap_, drift_bound_,
                                  skin_, step_drift_, pair_density_};
        w.put("softdem.scalars", scalars);
        w.put("softdem.stats", stats_);
        if constexpr (Forcing::kActive) {
            const double f[] = {static_cast<double>(forcing_.every), forcing_.sigma, forcing_.injected};
            w.put("softdem.forcing", f);
            w.put("softdem.forcing_rng", forcing_.rng.save());
        }
        if constexpr (Sizes::kActive) w.put_vector("softdem.pair_contacts", sizes_.pair_contacts);
        if constexpr (Boundary::kActive) {
            w.put("softdem.shear.rate", boundary_.rate);
            w.put("softdem.shear.stress", shear_.stress);
            w.put("softdem.shear.work", shear_.work);
            w.put("softdem.shear.since_build", shear_.since_build);
        }
    }
    void load(const CheckpointReader& r) override {
        x_ = r.get_vector<Vec3>("softdem.x", n_);
        v_ = r.get_vector<Vec3>("softdem.v", n_);
        w_ = r.get_vector<Vec3>("softdem.w", w_.size());
        f_ = r.get_vector<Vec3>("softdem.f", n_);
        torque_ = r.get_vector<Vec3>("softdem.torque", torque_.size());
        fixed_spin_ = r.get_vector<Vec3>("softdem.fixed_spin", fixed_spin_.size());
        image_ = r.get_vector<std::array<std::int32_t, 3>>("softdem.image", n_);
        id_ = r.get_vector<int>("softdem.id", n_);
        auto start = r.get_vector<int>("softdem.list.start", n_ + 1);
        auto partners = r.get_vector<int>("softdem.list.partners");
        auto history = r.get_vector<History>("softdem.list.history", partners.size());
        // Every index of a checkpoint is checked before use (a CRC only catches damage).
        r.require(start[0] == 0 && static_cast<std::size_t>(start[n_]) == partners.size(),
                  "softdem neighbour list: its row starts do not span its partner list");
        for (std::size_t i = 0; i < n_; ++i) // all rows first: then every start lies in [0, size]
            r.require(start[i] <= start[i + 1], fmt::format("softdem neighbour list: row {} starts after row {}", i, i + 1));
        for (std::size_t i = 0; i < n_; ++i) {
            for (int k = start[i]; k < start[i + 1]; ++k) {
                const int j = NeighborList<History>::index(partners[static_cast<std::size_t>(k)]);
                r.require(j > static_cast<int>(i) && j < static_cast<int>(n_),
                          fmt::format("softdem neighbour list: particle {} has partner {} (must lie in {}..{})", i, j,
                                      i + 1, n_ - 1));
            }
        }
        std::vector<char> seen(n_, 0);
        for (std::size_t i = 0; i < n_; ++i) {
            const int id = id_[i];
            r.require(id >= 0 && id < static_cast<int>(n_) && !seen[static_cast<std::size_t>(id)],
                      fmt::format("softdem.id is not a permutation of 0..{} (entry {} is {})", n_ - 1, i, id));
            seen[static_cast<std::size_t>(id)] = 1;
            bool finite = true;
            for (int d = 0; d < 3; ++d) finite = finite && std::isfinite(x_[i][d]) && std::isfinite(v_[i][d]) &&
                                                 std::isfinite(f_[i][d]);
            r.require(finite, fmt::format("particle {} has a non-finite position, velocity or force", i));
        }
        list_.restore(std::move(start), std::move(partners), std::move(history));
        if constexpr (Sizes::kActive) {
            sizes_.arrange(id_); // a valid permutation (checked above)
            sizes_.pair_contacts = r.get_vector<std::uint64_t>("softdem.pair_contacts", sizes_.table.pairs());
        }
        const auto s = r.get<std::array<double, 8>>("softdem.scalars");
        energy0_ = s[0], tr0_ = s[1], virial_interval_ = s[2], step_max_overlap_ = s[3], drift_bound_ = s[4];
        skin_ = s[5], step_drift_ = s[6], pair_density_ = s[7];
        bool finite = true;
        for (double x : s) finite = finite && std::isfinite(x);
        r.require(finite && energy0_ > 0.0 && skin_ > 0.0 && skin_ <= 2.0,
                  "softdem scalars out of range (non-finite, non-positive energy or skin outside (0, 2])");
        list_.set_cutoff(reach() + skin_);
        stats_ = r.get<Stats>("softdem.stats");
        if constexpr (Forcing::kActive) {
            const auto f = r.get<std::array<double, 3>>("softdem.forcing");
            r.require(f[0] == static_cast<double>(forcing_.every) && f[1] == forcing_.sigma,
                      "softdem.forcing: the checkpoint's kicks differ from the scene's thermostat (thermostat.noise, "
                      "thermostat.velocity_std and thermostat.kicks_per_collision may not change on resume)");
            r.require(std::isfinite(f[2]), "softdem.forcing: injected energy out of range");
            forcing_.injected = f[2];
            forcing_.rng.restore(r.get<std::array<std::uint64_t, 6>>("softdem.forcing_rng"));
        }
        if constexpr (Boundary::kActive) {
            r.require(r.get<double>("softdem.shear.rate") == boundary_.rate,
                      "softdem.shear: the checkpoint's shear rate differs from the scene's (shear.rate may not change "
                      "on resume)");
            shear_.stress = r.get<std::array<double, 9>>("softdem.shear.stress");
            shear_.work = r.get<double>("softdem.shear.work");
            shear_.since_build = r.get<std::uint64_t>("softdem.shear.since_build");
            bool ok = std::isfinite(shear_.work);
            for (double x : shear_.stress) ok = ok && std::isfinite(x);
            r.require(ok, "softdem.shear: non-finite stress or boundary work");
            shear_.offset = boundary_.offset(time());
        }
        find_forced();
    }

private:
    double translational() const {
        double e = 0;
        if constexpr (Sizes::kActive) {
            for (std::size_t i = 0; i < n_; ++i) e += norm2(v_[i]) / sizes_.inv_mass[i];
        } else {
            for (const auto& v : v_) e += norm2(v);
        }
        return 0.5 * e;
    }
    /// The contact distance the list must cover: one diameter, or a mixture's largest.
    double reach() const {
        if constexpr (Sizes::kActive) return sizes_.reach;
        else return 1.0;
    }
    double kinetic() const {
        double e = translational();
        if constexpr (kFriction && Sizes::kActive) {
            for (std::size_t i = 0; i < n_; ++i) e += 0.5 * norm2(w_[i]) / sizes_.inv_inertia[i];
        } else if constexpr (kFriction) {
            for (const auto& w : w_) e += 0.5 * ParticleState::kInertia * norm2(w);
        }
        return e;
    }
    const std::vector<Vec3>& spins() const {
        if constexpr (kFriction) return w_;
        else return fixed_spin_;
    }

    /// Advances k >= 1 steps of velocity Verlet, or fewer if stop() says so after a step. The
    /// second half-kick of each step is done in the same pass over the particles as the first
    /// half-kick and the drift of the next step (two additions in the same order as in separate
    /// passes, so the trajectory is the same bit for bit); the last one is done at the end.
    template <class Stop> void advance(std::uint64_t k, Stop&& stop) {
        for (std::uint64_t s = 0;;) {
            kick_drift(s > 0);
            if (needs_rebuild()) rebuild(n_ >= kReorderThreshold && stats_.rebuilds % kReorderEvery == 0);
            compute_forces();
            ++stats_.steps;
            if constexpr (Forcing::kActive)
                if (stats_.steps % forcing_.every == 0) forcing_.apply(v_); // kicks at the step's end
            if (step_max_overlap_ > max_overlap_) {
                finish_kick();
                fail_overlap();
            }
            if (++s == k || stop()) break;
        }
        finish_kick();
    }

    /// [second half-kick of the previous step,] half-kick, drift and wrap; zeroes the force and
    /// torque accumulators for the next force evaluation. Only the particles in contact at the
    /// last force evaluation (forced_) have a force or torque, so only they are kicked: adding
    /// an exact zero changes nothing, and the dense pass reads x and v alone.
    void kick_drift(bool finish_previous) {
        const double half = 0.5 * dt_;
        const double half_i = half / ParticleState::kInertia;
        for (const int i : forced_) {
            Vec3& v = v_[i];
            Vec3 f = f_[i];
            if constexpr (Sizes::kActive) f *= sizes_.inv_mass[i]; // F dt/(2 m_i)
            if (finish_previous) v += f * half;
            v += f * half;
            f_[i] = Vec3{};
            if constexpr (kFriction) {
                Vec3 t = torque_[i];
                if constexpr (Sizes::kActive) t *= sizes_.inv_inertia[i] * half; // T dt/(2 I_i)
                else t *= half_i;
                if (finish_previous) w_[i] += t;
                w_[i] += t;
                torque_[i] = Vec3{};
            }
            is_forced_[i] = 0;
        }
        forced_.clear();
        double vmax2 = 0.0;
        if constexpr (Boundary::kActive) {
            // Serial: the boundary work is summed in index order, the same bits for any threads.
            shear_.offset = boundary_.offset(static_cast<double>(stats_.steps + 1) * dt_);
            ++shear_.since_build;
            vmax2 = drift_sheared();
        } else if (threads_ > 1) {
            // Each particle on its own; the maximum does not depend on the order: the same bits
            // with any number of threads. (Only here: even an inactive parallel region costs a
            // serial step at N = 1000 a third of its time.)
#if defined(_OPENMP)
#pragma omp parallel num_threads(threads_) reduction(max : vmax2)
            {
                const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
                const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
                vmax2 = drift(n_ * t / nt, n_ * (t + 1) / nt);
            }
#endif
        } else {
            vmax2 = drift(0, n_);
        }
        // No particle has moved further than the sum over steps of the largest speed times dt:
        // rebuild before that bound exceeds half the skin.
        step_drift_ = std::sqrt(vmax2) * dt_;
        drift_bound_ += step_drift_;
    }

    /// Whether a pair outside the list may have come into contact: every sphere has moved at most
    /// drift_bound_ since the build, so a pair's distance by at most twice that; under shear an
    /// image across the sliding boundary also moves by J per unit time (theory.md 12.2).
    bool needs_rebuild() const {
        if constexpr (Boundary::kActive)
            return drift_bound_ + 0.5 * boundary_.jump() * dt_ * static_cast<double>(shear_.since_build) > 0.5 * skin_;
        else return drift_bound_ > 0.5 * skin_;
    }
    /// A new Verlet list (with a new skin if adaptive), renumbering first if asked.
    void rebuild(bool reorder) {
        if (adaptive_) skin_ = choose_skin();
        if (reorder) renumber();
        if constexpr (Boundary::kActive) {
            list_.build_sheared(x_, reach() + skin_, boundary_, shear_.offset);
            shear_.since_build = 0;
        } else {
            list_.build(x_, reach() + skin_);
        }
        ++stats_.rebuilds;
        stats_.skin = skin_;
        drift_bound_ = 0.0;
        // Pairs per particle in the shell between contact and the cutoff, per unit of
        // (cutoff^3 - 1): what a skin of another width would list.
        const double shell = std::pow(reach() + skin_, 3) - reach() * reach() * reach();
        pair_density_ = static_cast<double>(list_.pairs() - list_.touching()) / (static_cast<double>(n_) * shell);
    }

    /// The adaptive skin: the s that minimises the cost per particle-step
    ///   C(s) = rho ((1 + s)^3 - 1) + B(s) (2 u / s),
    /// in units of one pair check: the list pairs beyond contact (rho from the last list, at least
    /// the ideal-gas value n 2 pi / 3) plus the build cost B(s) = kBuildFixed + 13.5 n (1 + s)^3
    /// (the candidates of 13.5 cells one cutoff wide) spread over the s / (2 u) steps until the
    /// next rebuild, u being this step's largest displacement. Any skin gives the same trajectory
    /// (the list holds every pair that can touch), so this only sets the speed. The constants are
    /// from profiles on one machine (docs/engines.md); a poor guess costs speed, never accuracy.
    double choose_skin() const {
        const double L = box_.side;
        const double density = static_cast<double>(n_) / (L * L * L);
        const double rho = std::max(pair_density_, density * 2.0 * std::numbers::pi / 3.0);
        double best = max_skin_, best_cost = std::numeric_limits<double>::infinity();
        for (double s = std::min(kMinSkin, max_skin_);; s = std::min(s * 1.05, max_skin_)) {
            const double c3 = std::pow(reach() + s, 3);
            double drift = step_drift_;
            if constexpr (Boundary::kActive) drift += 0.5 * boundary_.jump() * dt_;
            const double cost = rho * (c3 - reach() * reach() * reach()) +
                                (kBuildFixed + 13.5 * density * c3) * 2.0 * drift / s;
            if (cost < best_cost) best_cost = cost, best = s;
            if (s >= max_skin_) break;
        }
        return best;
    }

    /// x += v dt and wrap for particles [begin, end); returns the largest |v|^2 among them.
    double drift(std::size_t begin, std::size_t end) {
        const double L = box_.side;
        double vmax2 = 0.0;
        for (std::size_t i = begin; i < end; ++i) {
            const Vec3 v = v_[i];
            Vec3& x = x_[i];
            x += v * dt_;
            vmax2 = std::max(vmax2, norm2(v));
            for (int d = 0; d < 3; ++d) wrap_periodic(x[d], L, image_[i][d]);
        }
        return vmax2;
    }
    /// Wraps one coordinate back into [0, L) (one step moves far less than a box length).
    static void wrap_periodic(double& x, double L, std::int32_t& image) {
        if (x < 0.0) {
            x += L;
            --image;
            if (x >= L) x = 0.0;
        } else if (x >= L) {
            x -= L;
            ++image;
        }
    }

    /// drift() with the Lees-Edwards wrap in y (x by the image offset, v_x by J; theory.md 12.1);
    /// the kinetic energy a wrap changes is work of the boundary.
    double drift_sheared() {
        const double L = box_.side;
        double vmax2 = 0.0;
        for (std::size_t i = 0; i < n_; ++i) {
            Vec3& v = v_[i];
            Vec3& x = x_[i];
            x += v * dt_;
            vmax2 = std::max(vmax2, norm2(v));
            const double vx = v.x;
            if (boundary_.wrap_y(x, v, shear_.offset, image_[i]) != 0) shear_.work += 0.5 * (v.x * v.x - vx * vx);
            for (int d = 0; d < 3; d += 2) wrap_periodic(x[d], L, image_[i][d]);
        }
        return vmax2;
    }

    void finish_kick() {
        const double half = 0.5 * dt_;
        for (const int i : forced_) {
            if constexpr (Sizes::kActive) v_[i] += f_[i] * (half * sizes_.inv_mass[i]);
            else v_[i] += f_[i] * half;
            if constexpr (kFriction && Sizes::kActive) w_[i] += torque_[i] * (half * sizes_.inv_inertia[i]);
            else if constexpr (kFriction) w_[i] += torque_[i] * (half / ParticleState::kInertia);
        }
    }

    void mark_forced(int i) {
        if (!is_forced_[i]) {
            is_forced_[i] = 1;
            forced_.push_back(i);
        }
    }
    /// The forced set from the stored forces (after a restart).
    void find_forced() {
        forced_.clear();
        std::fill(is_forced_.begin(), is_forced_.end(), 0);
        for (std::size_t i = 0; i < n_; ++i) {
            auto nonzero = [](const Vec3& a) { return a.x != 0.0 || a.y != 0.0 || a.z != 0.0; };
            bool any = nonzero(f_[i]);
            if constexpr (kFriction) any = any || nonzero(torque_[i]);
            if (any) mark_forced(static_cast<int>(i));
        }
    }

    /// Adds the contact forces and torques into f_ and torque_ (zeroed by kick_drift) and lists
    /// the particles that got one in forced_.
    void compute_forces() {
        Sums sums;
        if (threads_ > 1) {
            compute_forces_threaded(sums);
        } else {
            check_entries(0, list_.partners().size(), [&](std::size_t k, int i, int j, const Vec3& d, double r2) {
                contact(k, i, j, d, r2, sums);
            });
        }
        stats_.contacts += sums.begun;
        stats_.dissipated += sums.lost;
        stats_.contact_energy = sums.stored;
        stats_.virial_total += sums.virial * dt_;
        virial_interval_ += sums.virial * dt_;
        step_max_overlap_ = sums.max_overlap;
        stats_.max_overlap = std::max(stats_.max_overlap, sums.max_overlap);
    }

    struct Sums {
        double stored = 0.0, virial = 0.0, max_overlap = 0.0, lost = 0.0;
        std::uint64_t begun = 0;
    };

    /// List entries [k0, k1), pair by pair (most entries are not in contact, and most particles
    /// have no entry at all once the skin is small, so a loop over rows would cost more): calls
    /// touching(k, i, j, d, r2) for a pair in contact and forgets the history of a contact that
    /// has ended. Touches no entry outside [k0, k1).
    template <class F> void check_entries(std::size_t k0, std::size_t k1, F&& touching) {
        using List = NeighborList<History>;
        const auto& owner = list_.owners();
        auto& partner = list_.partners();
        for (std::size_t k = k0; k < k1; ++k) {
            const int entry = partner[k];
            const int j = List::index(entry);
            const int i = owner[k];
            const Vec3 d = displacement(i, j);
            const double r2 = norm2(d);
            if (r2 < contact2(i, j)) touching(k, i, j, d, r2);
            else if (List::live(entry)) {
                partner[k] = j;
                list_.history()[k] = History{};
            }
        }
    }

    /// The same as the serial loop, in two phases: the threads check their share of the list
    /// entries (the bulk of the work) and note the ones in contact; then the contacts are
    /// evaluated by one thread in entry order, exactly as the serial loop does. So forces, sums
    /// and histories are the same bits for any number of threads (tested).
    void compute_forces_threaded(Sums& sums) {
        const std::size_t end = list_.partners().size();
        touching_.resize(static_cast<std::size_t>(threads_));
#if defined(_OPENMP)
#pragma omp parallel num_threads(threads_)
#endif
        {
#if defined(_OPENMP)
            const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
            const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
#else
            const std::size_t t = 0, nt = 1;
#endif
            auto& mine = touching_[t];
            mine.clear();
            check_entries(end * t / nt, end * (t + 1) / nt,
                          [&](std::size_t k, int, int, const Vec3&, double) { mine.push_back(k); });
        }
        using List = NeighborList<History>;
        for (const auto& part : touching_)
            for (const std::size_t k : part) {
                const int j = List::index(list_.partners()[k]);
                const int i = list_.owners()[k];
                const Vec3 d = displacement(i, j);
                contact(k, i, j, d, norm2(d), sums);
            }
    }

    /// r_j - r_i to j's nearest image: periodic, or sheared (Lees-Edwards at this step's offset).
    Vec3 displacement(int i, int j) const {
        if constexpr (Boundary::kActive) {
            Vec3 d = x_[j] - x_[i];
            boundary_.minimum_image(d, shear_.offset);
            return d;
        } else {
            return box_.minimum_image(x_[j] - x_[i]);
        }
    }
    /// How many periods up j's image at displacement d from i is (Lees-Edwards; 0 when periodic).
    int image_periods(int i, int j, const Vec3& d) const {
        if constexpr (Boundary::kActive) return static_cast<int>(std::nearbyint((d.y - (x_[j].y - x_[i].y)) / box_.side));
        else return (void)i, (void)j, (void)d, 0;
    }
    /// The velocity of j's image `up` periods up: v_j, or under shear v_j + up J x.
    Vec3 image_velocity(int j, int up) const {
        if constexpr (Boundary::kActive) {
            Vec3 v = v_[j];
            v.x += up * boundary_.jump();
            return v;
        } else {
            (void)up;
            return v_[j];
        }
    }

    /// The squared contact distance of (i, j): 1, or (r_i + r_j)^2 in a mixture.
    double contact2(int i, int j) const {
        if constexpr (Sizes::kActive) {
            const double s = sizes_.radius[i] + sizes_.radius[j];
            return s * s;
        } else {
            (void)i, (void)j;
            return 1.0;
        }
    }
    double contact_distance(int i, int j) const {
        if constexpr (Sizes::kActive) return sizes_.radius[i] + sizes_.radius[j];
        else return (void)i, (void)j, 1.0;
    }

    /// Forces and torques of one pair in contact (list entry k, i < j, d = r_j - r_i).
    void contact(std::size_t k, int i, int j, const Vec3& d, double r2, Sums& sums) {
        using List = NeighborList<History>;
        auto& partner = list_.partners();
        History& h = list_.history()[k];
        const double r = std::sqrt(r2);
        const double overlap = contact_distance(i, j) - r;
        const Vec3 n = d * (-1.0 / r); // from j to i
        [[maybe_unused]] const int up = image_periods(i, j, d);
        const Vec3 vj = image_velocity(j, up);
        // The tangential spring of a new contact stretches only for the part of this step since
        // the spheres touched, overlap / (approach speed): a full dt made beta converge at first
        // order in dt (studies/engines, docs/decisions.md 30).
        [[maybe_unused]] double spring_dt = dt_;
        if (!List::live(partner[k])) {
            partner[k] |= List::kLive;
            ++sums.begun;
            if constexpr (Sizes::kActive) ++sizes_.pair_contacts[sizes_.pair(i, j)];
            if constexpr (kFriction) {
                const double approach = -dot(v_[i] - vj, n);
                if (approach * dt_ > overlap) spring_dt = overlap / approach;
            }
        }
        mark_forced(i);
        mark_forced(j);
        const auto nf = normal_force(i, j, n, vj, overlap, h, sums);
        sums.lost += nf.dissipated;
        Vec3 force = n * nf.force;
        if constexpr (kFriction) {
            // Lever arm r/2 (the contact point halfway between the centres) makes the
            // torques conserve angular momentum exactly, overlap or not. Unequal spheres: the
            // contact point halfway through the overlap, arms a_i - delta/2 and a_j - delta/2,
            // which also add up to r (theory.md 11.6).
            [[maybe_unused]] const double arm = 0.5 * r;
            // The spring stretches by the contact-point slip over the step, g_t dt with the
            // velocities of mid-step (v_, w_ hold them here): taken in the mid-step geometry,
            // where the drift put the centres halfway, and carried into this step's tangent
            // plane. Projected on this step's normal instead, g_t picks up -g_n dn/dt dt/2 of
            // the approach speed, a bias of one sign over the step that made beta converge at
            // first order in dt (docs/decisions.md 32).
            const Vec3 dh = d - (vj - v_[i]) * (0.5 * dt_);
            const double rh = std::sqrt(norm2(dh));
            const Vec3 nh = dh * (-1.0 / rh);
            Vec3 gc;
            if constexpr (Sizes::kActive) {
                const double half_h = 0.5 * (contact_distance(i, j) - rh);
                gc = v_[i] - vj - cross(w_[i] * (sizes_.radius[i] - half_h) + w_[j] * (sizes_.radius[j] - half_h), nh);
            } else {
                gc = v_[i] - vj - cross((w_[i] + w_[j]) * (0.5 * rh), nh);
            }
            Vec3 gt = gc - nh * dot(gc, nh);
            gt -= n * dot(gt, n);
            const Tangential& tangential = tangential_model(i, j);
            const auto tf = tangential.force(h.tangential, n, gt, nf.force, overlap, spring_dt);
            sums.lost += tf.dissipated;
            sums.stored += tangential.energy(h.tangential);
            force += tf.force;
            if constexpr (Sizes::kActive) {
                torque_[i] += cross(n * -(sizes_.radius[i] - 0.5 * overlap), tf.force);
                torque_[j] += cross(n * -(sizes_.radius[j] - 0.5 * overlap), tf.force);
            } else {
                const Vec3 tq = cross(n * -arm, tf.force);
                torque_[i] += tq;
                torque_[j] += tq;
            }
        }
        f_[i] += force;
        f_[j] -= force;
        sums.virial += r * nf.force;
        if constexpr (Boundary::kActive) {
            // The pressure tensor's contact part, r_ij (x) F_i with r_ij = -d (theory.md 12.3), and the
            // power of the boundary: an image k periods up moves k J faster, so k J F_i,x (theory.md 12.2).
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) shear_.stress[3 * a + b] -= d[a] * force[b] * dt_;
            if (up != 0) shear_.work += up * boundary_.jump() * force.x * dt_;
        }
        // In diameters of the reference species, or (mixtures) of the pair's contact distance.
        if constexpr (Sizes::kActive) sums.max_overlap = std::max(sums.max_overlap, overlap / contact_distance(i, j));
        else sums.max_overlap = std::max(sums.max_overlap, overlap);
    }

    /// The viscoelastic normal model of (i, j): the scene's, or (mixtures) the pair of species' own.
    const Normal& normal_model(int i, int j) const {
        if constexpr (Sizes::kActive) return sizes_.pair_model[sizes_.pair(i, j)];
        else return (void)i, (void)j, model_.normal;
    }
    /// The tangential spring of (i, j): the scene's, or (mixtures) the pair of species' own.
    const Tangential& tangential_model(int i, int j) const {
        if constexpr (Sizes::kActive) return sizes_.pair_tangential[sizes_.pair(i, j)];
        else return (void)i, (void)j, model_.tangential;
    }

    /// The normal force and its energy terms; `sums.stored` gets the recoverable energy.
    auto normal_force(int i, int j, const Vec3& n, const Vec3& vj, double overlap, History& h, Sums& sums) {
        if constexpr (Normal::kRate) {
            // The overlap's rate from the mid-step velocities (v_ holds them here); the history's
            // one number holds the contact's previous force (hertz_viscoelastic.hpp).
            const Normal& model = normal_model(i, j);
            const auto nf = model.force(overlap, -dot(v_[i] - vj, n), h.normal.max_overlap, dt_);
            sums.stored += model.recoverable(overlap);
            return nf;
        } else if constexpr (Sizes::kActive) { // each pair of species its own spring (theory.md 11.5)
            (void)n, (void)vj;
            const WaltonBraun& model = sizes_.pair_model[sizes_.pair(i, j)];
            const auto nf = model.force(overlap, h.normal.max_overlap);
            sums.stored += model.recoverable(overlap, h.normal.max_overlap);
            return nf;
        } else {
            (void)i, (void)j, (void)n, (void)vj;
            const auto nf = model_.normal.force(overlap, h.normal.max_overlap);
            sums.stored += model_.normal.recoverable(overlap, h.normal.max_overlap);
            return nf;
        }
    }

    [[noreturn]] void fail_overlap() const {
        // The impact that compresses an equal-sphere contact this far on its elastic loading branch
        // (the model's impact_speed; mixtures' pairs differ, so none is named there).
        std::string cause;
        if constexpr (requires { model_.normal.impact_speed(1.0); }) {
            const double v = model_.normal.impact_speed(step_max_overlap_);
            cause = fmt::format(": an impact at about {:.3g} m/s ({:.3g} initial velocity_std) compresses a contact "
                                "that far",
                                v * v0_si_, v);
        }
        const double steps = tc_si_ / dt_si_;
        const std::string advice =
            steps >= 20.0
                ? fmt::format("the step resolves a contact (t_c = {:.4g} s) with {:.3g} steps, so the springs are too soft "
                              "for this impact: give stiffer springs (softdem.young_modulus, softdem.loading_stiffness "
                              "or viscoelastic.young_modulus) or a larger softdem.max_overlap (at most 0.5)",
                              tc_si_, steps)
                : fmt::format("the step resolves a contact (t_c = {:.4g} s) with only {:.3g} steps: use dt <= t_c/50 = "
                              "{:.4g} s (omit softdem.dt); if it persists, stiffer springs or a larger "
                              "softdem.max_overlap",
                              tc_si_, steps, tc_si_ / 50);
        throw PhysicsError(fmt::format("overlap {:.3g} diameters exceeds softdem.max_overlap = {} at t = {:.6g} "
                                       "(reduced){}; {}",
                                       step_max_overlap_, max_overlap_, time(), cause, advice));
    }

    void check_energy() const {
        const double e = kinetic() + stats_.contact_energy;
        if (!(e <= 1.01 * (energy0_ + injected_energy())))
            throw PhysicsError(fmt::format(
                "unstable time step: the energy grew to {:.4g} times its initial value{} at t = {:.6g} (reduced), "
                "which no contact model allows; t_c = {:.4g} s, dt = {:.4g} s ({:.3g} steps per contact); use dt <= "
                "t_c/50 = {:.4g} s",
                e / (energy0_ + injected_energy()), Forcing::kActive ? " plus the energy the thermostat injected" : "",
                time(), tc_si_, dt_si_, tc_si_ / dt_si_, tc_si_ / 50));
    }

    void interpolate_sample(RunSetup& setup, double t0, double ts, bool final_sample = false) {
        const auto timing = setup.sampler.timer(); // interpolating the state is part of a sample's cost
        const double f = (ts - t0) / dt_;
        s_x_.resize(n_);
        s_v_.resize(n_);
        s_img_ = prev_img_;
        if constexpr (Boundary::kActive) {
            interpolate_sheared(f, boundary_.offset(ts));
        } else {
            for (std::size_t i = 0; i < n_; ++i) {
                Vec3 p = prev_x_[i] + box_.minimum_image(x_[i] - prev_x_[i]) * f;
                for (int d = 0; d < 3; ++d) s_img_[i][d] += box_.wrap(p[d]);
                s_x_[i] = p;
                s_v_[i] = prev_v_[i] + (v_[i] - prev_v_[i]) * f;
            }
        }
        if constexpr (kFriction) {
            s_w_.resize(n_);
            for (std::size_t i = 0; i < n_; ++i) s_w_[i] = prev_w_[i] + (w_[i] - prev_w_[i]) * f;
            sample_now(setup, ts, s_x_, s_v_, s_w_, final_sample, &s_img_);
        } else {
            sample_now(setup, ts, s_x_, s_v_, fixed_spin_, final_sample, &s_img_);
        }
    }

    /// The interpolation under shear: a sphere that crossed y = 0 or L in this step is taken back
    /// to its image on the side it came from (position by the offset of the step's end, v_x by J)
    /// before interpolating, and the result is wrapped with the offset at the sample time o.
    void interpolate_sheared(double f, double o) {
        for (std::size_t i = 0; i < n_; ++i) {
            Vec3 x = x_[i], v = v_[i];
            const int k = image_[i][1] - prev_img_[i][1]; // periods moved up: back to the old image
            if (k != 0) {
                x.y += k * box_.side;
                x.x += k * shear_.offset;
                v.x += k * boundary_.jump();
            }
            Vec3 dx = x - prev_x_[i];
            for (int d = 0; d < 3; d += 2) dx[d] -= box_.side * std::nearbyint(dx[d] / box_.side);
            Vec3 p = prev_x_[i] + dx * f;
            Vec3 u = prev_v_[i] + (v - prev_v_[i]) * f;
            s_img_[i] = prev_img_[i];
            boundary_.wrap_y(p, u, o, s_img_[i]);
            for (int d = 0; d < 3; d += 2) s_img_[i][d] += box_.wrap(p[d]);
            s_x_[i] = p;
            s_v_[i] = u;
        }
    }

    /// Internal order -> the user's particle ids.
    template <class T> std::vector<T> by_id(const std::vector<T>& v) const {
        std::vector<T> out(v.size());
        for (std::size_t i = 0; i < v.size(); ++i) out[id_[i]] = v[i];
        return out;
    }

    /// Renumbers the particles in cell order so that neighbours are close in memory (large
    /// systems are otherwise bound by cache misses); contact history follows its pairs.
    void renumber() {
        CellList cells(box_.side, n_, reach() + skin_);
        std::vector<int> key(n_), new_index(n_);
        for (std::size_t i = 0; i < n_; ++i) key[i] = cells.cell_index(x_[i]);
        const auto order = order_by_key(key);
        for (std::size_t k = 0; k < n_; ++k) new_index[order[k]] = static_cast<int>(k);
        permute(order, x_, v_, w_, f_, torque_, fixed_spin_, image_, id_);
        if constexpr (Sizes::kActive) sizes_.arrange(id_);
        list_.renumber(new_index);
    }

    void sample_now(RunSetup& setup, double t, const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                    const std::vector<Vec3>& w, bool final_sample,
                    const std::vector<std::array<std::int32_t, 3>>* img = nullptr) {
        const auto timing = setup.sampler.timer();
        out_x_ = by_id(x);
        out_v_ = by_id(v);
        out_w_ = by_id(w);
        out_img_ = by_id(img ? *img : image_);
        EngineCounters c;
        c.events = stats_.steps;
        c.collisions = stats_.contacts;
        c.dissipated_energy = stats_.dissipated;
        if constexpr (Forcing::kActive) c.injected_energy = forcing_.injected;
        c.contact_energy = stats_.contact_energy;
        c.virial = virial_interval_;
        if constexpr (Sizes::kActive) c.pair_collisions = sizes_.pair_contacts;
        if constexpr (Boundary::kActive) {
            c.injected_energy = shear_.work;
            c.stress = shear_.stress;
        }
        if (setup.sampler.take(t, out_x_, out_v_, out_w_, out_img_, box_.side, c, final_sample)) {
            virial_interval_ = 0.0; // a tally between samples leaves the interval running
            if constexpr (Boundary::kActive) shear_.stress = {};
        }
    }

    static constexpr double kMinSkin = 0.01, kBuildFixed = 20.0; // see choose_skin()
    static constexpr std::size_t kReorderThreshold = 20000; // below, everything is in cache
    static constexpr std::uint64_t kReorderEvery = 10;       // every 10th list rebuild
    ContactModelOf<Normal, Tangential> model_;
    [[no_unique_address]] Forcing forcing_;
    [[no_unique_address]] Sizes sizes_;
    [[no_unique_address]] Boundary boundary_;
    [[no_unique_address]] std::conditional_t<Boundary::kActive, ShearTally, NoShearTally> shear_;
    double dt_, skin_, max_overlap_, tc_si_, dt_si_, v0_si_ = 0;
    double eta_contacts_ = 0, eta_time_ = 0; // the progress estimate's last (contacts, time)
    std::size_t n_;
    PeriodicBox box_;
    NeighborList<History> list_;
    std::vector<Vec3> x_, v_, w_, f_, torque_, fixed_spin_;
    std::vector<std::array<std::int32_t, 3>> image_;
    std::vector<Vec3> prev_x_, prev_v_, prev_w_, s_x_, s_v_, s_w_;
    std::vector<std::array<std::int32_t, 3>> s_img_, prev_img_, out_img_;
    std::vector<Vec3> out_x_, out_v_, out_w_;
    std::vector<int> id_; // internal index -> user's particle id
    std::vector<int> forced_;               // particles with a force or torque (any order)
    std::vector<std::uint8_t> is_forced_;   // membership flags of forced_
    bool adaptive_;
    double max_skin_;
    int threads_;
    std::vector<std::vector<std::size_t>> touching_; // per thread: list entries in contact
    double energy0_ = 0, tr0_ = 0, virial_interval_ = 0, step_max_overlap_ = 0, drift_bound_ = 0;
    double step_drift_ = 0, pair_density_ = 0;
    Stats stats_;
};

} // namespace gg::softdem
