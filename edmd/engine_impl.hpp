#pragma once
// The event loop, one instantiation per collision rule (see collision_rule.hpp).
//
// Scheme (docs/engines.md): delayed states (each particle carries its own time stamp and is
// streamed only when touched); a cubic cell grid with cells of at least one diameter and
// cell-crossing events; one queue entry per particle, its earliest of (best collision
// candidate, next cell crossing); lazy invalidation by per-particle collision counters: a
// collision candidate stores its partner's counter and is discarded on pop if it changed. A
// crossing keeps a still-valid candidate and scans only the 9 cells that entered the
// neighbourhood. Sampling reads positions streamed into scratch arrays, so it never touches
// the trajectory. Velocities are rescaled (exactly, the hard-sphere dynamics being scale-free)
// whenever the translational energy has dropped by `rescale_threshold`; internal time then
// restarts at 0 and phys = t_off + lambda * internal.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <numeric>
#include <type_traits>

#include "analysis/theory.hpp"
#include "box.hpp"
#include "collision_rule.hpp"
#include "contact_time.hpp"
#include "engine.hpp"
#include "error.hpp"
#include "forcing.hpp"
#include "calendar_queue.hpp"
#include "huge_pages.hpp"
#include "pair_scan.hpp"
#include "io/checkpoint.hpp"
#include "lees_edwards.hpp"
#include "renumbering.hpp"
#include "sizes.hpp"

namespace gg::edmd {

/// What a sheared loop keeps (Boundary = LeesEdwards; theory.md 12): the slide events (the image
/// offset passes a multiple of the cell width at slide k, and the band of cells across the
/// sliding boundary moves by one; next_slide caches the time of the next), the work of the
/// boundaries and the collisional stress sum
/// r_ij (x) impulse_i since the last sample.
struct ShearTally {
    std::uint64_t slides = 0;
    double next_slide = 0.0, work = 0.0;
    std::array<double, 9> stress{};
};
struct NoShearTally {};

template <class Rule, class Forcing = NoForcing, class Sizes = EqualSpheres, class Boundary = Periodic>
class Loop final : public Simulation {
    static_assert(!(Forcing::kActive && Sizes::kActive), "the thermostat's kicks assume equal masses");
    static_assert(!Boundary::kActive || (!Forcing::kActive && !Sizes::kActive),
                  "shear: spheres of one size, no thermostat");

public:
    Loop(const Scene& scene, ParticleState st, Rule rule, Options opt, Forcing forcing = {}, Boundary boundary = {})
        : rule_(rule), opt_(opt), forcing_(forcing), boundary_(boundary), n_(st.size()), box_{st.box_side}, L_(st.box_side),
          nu_(scene.box.solid_fraction), t_unit_(scene.units().time()) {
        if constexpr (Sizes::kActive) sizes_ = Sizes(scene, st);
        // A driven gas keeps its energy scale: no velocity rescaling (its kicks are in physical units).
        if constexpr (Forcing::kActive) opt_.rescale_threshold = 0.0;
        // Nor a sheared one (the shear rate sets it).
        if constexpr (Boundary::kActive) opt_.rescale_threshold = 0.0;
        body_.resize(n_);
        for (std::size_t i = 0; i < n_; ++i) body_[i] = {st.position[i], 0.0, st.velocity[i], 0};
        image_ = std::move(st.image);
        if constexpr (Rule::kRotation) {
            w_ = std::move(st.angular_velocity);
            if (w_.size() != n_) w_.assign(n_, Vec3{});
        } else {
            fixed_spin_ = std::move(st.angular_velocity); // never changes without friction
        }
        if constexpr (Rule::kTc) {
            tc_phys_ = scene.edmd.tc / scene.units().time();
            last_.assign(n_, -kNever);
        }
        id_.resize(n_);
        std::iota(id_.begin(), id_.end(), 0);
        ev_.assign(n_, Pending{});
        // Cells at least one diameter wide, wider in dilute gases (about kCellOccupancy spheres
        // each): fewer crossing events for a few more candidates per scan.
        // (Never fewer than 3 per side where one-diameter cells allow 3: the single-cell mode
        // scans 27 images of everything.)
        // (Mixtures: at least the largest diameter.)
        const double reach = cell_reach();
        nc_ = static_cast<int>(std::floor(L_ / std::max(reach, std::cbrt(kCellOccupancy * L_ * L_ * L_ / static_cast<double>(n_)))));
        nc_ = std::max(nc_, std::min(3, static_cast<int>(std::floor(L_ / reach))));
        if (nc_ < 3) nc_ = 1;
        nc_ = std::min(nc_, kMaxCellsPerSide); // wider cells beyond: still correct
        // Shear: the band of 4 cells across the sliding boundary must be 4 distinct cells (edmd::validate).
        if constexpr (Boundary::kActive) nc_ = std::max(nc_, 4);
        cw_ = L_ / nc_;
        if constexpr (Boundary::kActive) shear_.next_slide = slide_time(1);
        make_offsets();
        prefetch_ = n_ >= kReorderThreshold;
        occ_.assign(static_cast<std::size_t>(nc_) * nc_ * nc_, 0);
        cells_.assign(occ_.size() * kBlock_ + kCopy, 0);
        size_scratch();
        energy_ = translational_energy();
        energy0_ = energy_;
        energy_ref_ = energy_;
        update_tc_clock();
        if (prefetch_) {
            queue_.keep_in_heap(3);             // upcoming() names the next two events
            queue_.set_events_per_block(32.0); // measured 4-7 % faster at N = 256000, 1-3 % slower at 1372
        }
        queue_.reset(n_);
        window_counts_ = counts();
        window_sqrt_t_ = std::sqrt(2.0 * energy_ / (3.0 * n_));
        reorder();
    }

    // ------------------------------------------------------------------ Simulation interface
    void advance_to(double t) override {
        // to_internal() is re-evaluated: a rescaling inside the loop restarts the internal clock.
        while (next_time() <= to_internal(t)) process_one();
        if (t > phys(now_)) now_ = to_internal(t);
    }
    void advance_collisions(std::uint64_t k) override {
        const std::uint64_t target = stats_.collisions + k;
        while (stats_.collisions < target) process_one();
    }
    double time() const override { return phys(now_); }
    ParticleState state() const override {
        ParticleState s;
        s.box_side = L_;
        fill_scratch(now_, s.position, s.velocity, s.angular_velocity, s.image);
        if constexpr (Sizes::kActive) {
            s.mass.resize(n_);
            s.diameter.resize(n_);
            for (std::size_t i = 0; i < n_; ++i) s.diameter[i] = sizes_.user_diameter(i), s.mass[i] = sizes_.user_mass(i);
        }
        return s;
    }
    const Stats& stats() const override { return stats_; }
    double injected_energy() const override {
        if constexpr (Forcing::kActive) return forcing_.injected;
        else if constexpr (Boundary::kActive) return shear_.work;
        else return 0.0;
    }
    void record_collisions(std::vector<CollisionRecord>* log) override { log_ = log; }

    void run(RunSetup& setup) override {
        const Scene& sc = setup.scene;
        const Units u = sc.units();
        const bool by_duration = sc.run.collisions_per_particle <= 0 && sc.run.energy_ratio <= 0;
        const double t_stop = by_duration ? u.to_reduced_time(sc.run.duration) : kNever;
        const double coll_stop = sc.run.collisions_per_particle > 0
                                     ? sc.run.collisions_per_particle * 0.5 * static_cast<double>(n_)
                                     : kNever;
        const double e_stop = sc.run.energy_ratio > 0 ? sc.run.energy_ratio * energy0_ : -1.0;
        const double tau = u.to_reduced_time(sc.derived.haff_tau);
        auto fraction = [&]() {
            double f = 0.0;
            if (by_duration)
                f = std::isfinite(tau) ? std::log1p(phys(now_) / tau) / std::log1p(t_stop / tau)
                                       : phys(now_) / t_stop;
            if (coll_stop < kNever) f = std::max(f, static_cast<double>(stats_.collisions) / coll_stop);
            if (e_stop > 0) f = std::max(f, std::log(energy0_ / phys_energy()) / std::log(energy0_ / e_stop));
            return std::clamp(f, 0.0, 1.0);
        };
        auto publish = [&]() {
            setup.result.events = stats_.events;
            setup.result.collisions = stats_.collisions;
            setup.result.rescalings = stats_.rescalings;
            setup.result.t_end = u.to_si_time(phys(now_));
        };
        if (setup.resume) load(*setup.resume);
        std::uint64_t tick = 0, last_collisions = stats_.collisions, last_collision_event = stats_.events;
        try {
            while (true) {
                const double t_sample = to_internal(setup.sampler.next_time());
                const double t_end = to_internal(t_stop);
                const double t_event = next_time();
                if (t_sample <= t_event && t_sample <= t_end) {
                    sample(setup, setup.sampler.next_time(), false);
                    publish();
                    continue;
                }
                if (t_end <= t_event) {
                    now_ = t_end;
                    break;
                }
                process_one();
                if (stats_.collisions != last_collisions) {
                    last_collisions = stats_.collisions;
                    last_collision_event = stats_.events;
                } else if (!by_duration && stats_.events - last_collision_event > 1000 * n_ + 1000000) {
                    throw PhysicsError(fmt::format(
                        "the gas has stopped colliding: {} events without a collision at t = {:.6g} s "
                        "(the spheres no longer approach each other), so the stop condition ({}) cannot be "
                        "met; use run.duration",
                        stats_.events - last_collision_event, u.to_si_time(phys(now_)), sc.stop_description()));
                }
                if (static_cast<double>(stats_.collisions) >= coll_stop) break;
                if (e_stop > 0 && phys_energy() < e_stop) break;
                if ((++tick & 0x3ff) == 0) {
                    check_range(u);
                    if (setup.checkpointer && setup.checkpointer->due(phys(now_)))
                        setup.checkpointer->write(phys(now_), [&](CheckpointWriter& w) { save(w); });
                }
                if ((tick & 0x3fff) == 0) {
                    publish();
                    setup.progress.update(u.to_si_time(phys(now_)), stats_.events,
                                          phys_energy() / energy0_, fraction());
                }
            }
        } catch (const Error&) {
            publish();
            throw;
        }
        publish();
        if (setup.sampler.taken() == 0 || setup.sampler.last_time() < phys(now_))
            sample(setup, phys(now_), true);
        publish();
    }

    /// Stops the run (exit 3) before its time or energy leaves the range of double precision,
    /// which scene validation predicts from Haff's law but clustering or roughness may reach
    /// earlier; checked every 1024 events, where a run's time grows by well under a factor 10.
    void check_range(const Units& u) const {
        const double t = phys(now_), ratio = phys_energy() / energy0_;
        const double t_max = std::min(1e300, 1e300 / u.time());
        const double e_min = std::max(1e-280, 1e-290 / (u.energy() * energy0_));
        if (t < t_max && ratio > e_min && std::isfinite(t) && std::isfinite(ratio)) return;
        throw PhysicsError(fmt::format(
            "the run reached the edge of double precision at t = {:.4g} s, E_tr/E0 = {:.4g}, after {:.6g} "
            "collisions per particle (this scene can follow t < {:.3g} s and E/E0 > {:.3g}); the output up to "
            "here is complete. Stop earlier (run.collisions_per_particle, run.energy_ratio or run.duration)",
            u.to_si_time(t), ratio, 2.0 * static_cast<double>(stats_.collisions) / static_cast<double>(n_),
            u.to_si_time(t_max), e_min));
    }

    /// The complete dynamic state, for bit-identical continuation.
    void save(CheckpointWriter& w) const override {
        // Records keep the layout of the first checkpoint version (engine structs may change).
        std::vector<SavedBody> body(n_);
        for (std::size_t i = 0; i < n_; ++i) body[i] = {body_[i].r, body_[i].t, body_[i].v};
        w.put_vector("edmd.body", body);
        w.put_vector("edmd.spin", w_);
        w.put_vector("edmd.fixed_spin", fixed_spin_);
        w.put_vector("edmd.last", last_);
        w.put_vector("edmd.count", counts());
        w.put_vector("edmd.id", id_);
        w.put_vector("edmd.image", image_);
        std::vector<int> cell(n_);
        for (std::size_t i = 0; i < n_; ++i) cell[i] = ev_[i].cell;
        w.put_vector("edmd.cell", cell);
        std::vector<SavedEvent> events(n_);
        for (std::size_t i = 0; i < n_; ++i) {
            const Pending& p = ev_[i];
            SavedEvent& e = events[i];
            e = {p.coll_t, p.partner, p.shift, p.partner_count, p.cross_t, p.cross_dim, p.cross_dir, {}, {}};
            for (int d = 0; d < 3; ++d) e.face_t[d] = p.face_t[d], e.face_dir[d] = p.face_dir[d];
        }
        w.put_vector("edmd.events", events);
        const double clock[] = {now_, t_off_, lambda_, inv_lambda_, energy_, energy0_, energy_ref_, tc_int_,
                                virial_interval_, window_time_, window_sqrt_t_};
        w.put("edmd.clock", clock);
        w.put("edmd.stats", stats_);
        w.put("edmd.window_start", window_start_);
        w.put_vector("edmd.window_counts", window_counts_);
        if constexpr (Forcing::kActive) {
            const double f[] = {forcing_.interval, forcing_.sigma, forcing_.next, forcing_.injected};
            w.put("edmd.forcing", f);
            w.put("edmd.forcing_rng", forcing_.rng.save());
            w.put_vector("edmd.forcing_order", forcing_.order);
            w.put("edmd.forcing_pos", static_cast<std::uint64_t>(forcing_.pos));
        }
        if constexpr (Sizes::kActive) w.put_vector("edmd.pair_collisions", sizes_.pair_collisions);
        if constexpr (Boundary::kActive) {
            const double sh[] = {boundary_.rate, shear_.work};
            w.put("edmd.shear", sh);
            w.put("edmd.shear.slides", shear_.slides);
            w.put("edmd.shear.stress", shear_.stress);
        }
    }
    void load(const CheckpointReader& r) override {
        const auto body = r.get_vector<SavedBody>("edmd.body", n_);
        const auto count = r.get_vector<std::uint64_t>("edmd.count", n_);
        for (std::size_t i = 0; i < n_; ++i) body_[i] = {body[i].r, body[i].t, body[i].v, count[i]};
        w_ = r.get_vector<Vec3>("edmd.spin", w_.size());
        fixed_spin_ = r.get_vector<Vec3>("edmd.fixed_spin", fixed_spin_.size());
        last_ = r.get_vector<double>("edmd.last", last_.size());
        id_ = r.get_vector<int>("edmd.id", n_);
        if constexpr (Sizes::kActive)
            sizes_.pair_collisions = r.get_vector<std::uint64_t>("edmd.pair_collisions", sizes_.table.pairs());
        image_ = r.get_vector<std::array<std::int32_t, 3>>("edmd.image", n_);
        const auto cell = r.get_vector<int>("edmd.cell", n_);
        const auto events = r.get_vector<SavedEvent>("edmd.events", n_);
        for (std::size_t i = 0; i < n_; ++i) {
            const SavedEvent& e = events[i];
            Pending& p = ev_[i];
            p.coll_t = e.coll_t, p.cross_t = e.cross_t, p.partner = e.partner;
            p.partner_count = static_cast<std::uint32_t>(e.partner_count);
            p.shift = static_cast<std::int8_t>(e.shift), p.cross_dim = static_cast<std::int8_t>(e.cross_dim);
            p.cross_dir = static_cast<std::int8_t>(e.cross_dir);
            for (int d = 0; d < 3; ++d) p.face_t[d] = e.face_t[d], p.face_dir[d] = static_cast<std::int8_t>(e.face_dir[d]);
        }
        using Clock = std::array<double, 11>;
        const Clock k = r.get<Clock>("edmd.clock");
        now_ = k[0], t_off_ = k[1], lambda_ = k[2], inv_lambda_ = k[3], energy_ = k[4], energy0_ = k[5];
        energy_ref_ = k[6], tc_int_ = k[7], virial_interval_ = k[8], window_time_ = k[9], window_sqrt_t_ = k[10];
        sync_rule_scale();
        stats_ = r.get<Stats>("edmd.stats");
        window_start_ = r.get<std::uint64_t>("edmd.window_start");
        window_counts_ = r.get_vector<std::uint64_t>("edmd.window_counts", n_);
        r.require(std::isfinite(now_) && std::isfinite(t_off_) && std::isfinite(lambda_) && lambda_ > 0.0 &&
                      std::isfinite(inv_lambda_) && inv_lambda_ > 0.0 && std::isfinite(energy_) && energy_ >= 0.0 &&
                      std::isfinite(energy0_) && energy0_ > 0.0 && std::isfinite(energy_ref_) && energy_ref_ > 0.0 &&
                      std::isfinite(tc_int_) && tc_int_ >= 0.0 && std::isfinite(window_time_) &&
                      std::isfinite(window_sqrt_t_),
                  "edmd clock out of range (non-finite time or non-positive energy or scale)");
        r.require(window_start_ <= stats_.collisions, "edmd collapse window starts after the last collision");
        if constexpr (Forcing::kActive) {
            const auto f = r.get<std::array<double, 4>>("edmd.forcing");
            r.require(f[0] == forcing_.interval && f[1] == forcing_.sigma,
                      "edmd.forcing: the checkpoint's kicks differ from the scene's thermostat (thermostat.noise, "
                      "thermostat.velocity_std and thermostat.kicks_per_collision may not change on resume)");
            r.require(std::isfinite(f[2]) && f[2] >= now_ && std::isfinite(f[3]), "edmd.forcing: next kick out of range");
            forcing_.next = f[2];
            forcing_.injected = f[3];
            forcing_.rng.restore(r.get<std::array<std::uint64_t, 6>>("edmd.forcing_rng"));
            forcing_.order = r.get_vector<int>("edmd.forcing_order", n_);
            const auto pos = r.get<std::uint64_t>("edmd.forcing_pos");
            std::vector<char> seen(n_, 0);
            for (const int q : forcing_.order) {
                r.require(q >= 0 && static_cast<std::size_t>(q) < n_ && !seen[static_cast<std::size_t>(q)],
                          "edmd.forcing_order is not a permutation of the spheres");
                seen[static_cast<std::size_t>(q)] = 1;
            }
            r.require(pos <= n_, "edmd.forcing_pos beyond the round");
            forcing_.pos = static_cast<std::size_t>(pos);
        }
        if constexpr (Boundary::kActive) {
            const auto sh = r.get<std::array<double, 2>>("edmd.shear");
            r.require(sh[0] == boundary_.rate, "edmd.shear: the checkpoint's shear rate differs from the scene's "
                                               "(shear.rate may not change on resume)");
            shear_.slides = r.get<std::uint64_t>("edmd.shear.slides");
            shear_.next_slide = slide_time(shear_.slides + 1);
            shear_.work = sh[1];
            shear_.stress = r.get<std::array<double, 9>>("edmd.shear.stress");
            bool ok = std::isfinite(shear_.work) && slide_time(shear_.slides) <= now_ && shear_.next_slide >= now_;
            for (double x : shear_.stress) ok = ok && std::isfinite(x);
            r.require(ok, "edmd.shear: slide count, boundary work or stress out of range");
        }
        validate_loaded(r, cell, events);
        if constexpr (Sizes::kActive) sizes_.arrange(id_); // the permutation is valid now
        // The order within a cell is not part of the state: ties between candidates are broken
        // by particle id (scan_block), so the cells are refilled in index order.
        clear_cells();
        for (std::size_t i = 0; i < n_; ++i) {
            int c[3];
            coords(cell[i], c);
            insert(static_cast<int>(i), c[0], c[1], c[2]);
        }
        // The queue's layout may differ, but its pop order is fixed by the (time, id) order.
        queue_.reset(n_, now_);
        for (std::size_t i = 0; i < n_; ++i) schedule(static_cast<int>(i));
    }

private:
    // Every index and time of a checkpoint is checked before use: a CRC only catches damage, not
    // a file written by something else (a partner index out of range would be read as memory).
    template <class SavedEvents>
    void validate_loaded(const CheckpointReader& r, const std::vector<int>& cell, const SavedEvents& events) const {
        const int n = static_cast<int>(n_);
        std::vector<char> seen(n_, 0);
        for (std::size_t i = 0; i < n_; ++i) {
            const int id = id_[i];
            r.require(id >= 0 && id < n && !seen[static_cast<std::size_t>(id)],
                      fmt::format("edmd.id is not a permutation of 0..{} (entry {} is {})", n - 1, i, id));
            seen[static_cast<std::size_t>(id)] = 1;
            const auto& b = body_[i];
            r.require(std::isfinite(b.r[0]) && std::isfinite(b.r[1]) && std::isfinite(b.r[2]) && std::isfinite(b.t) &&
                          std::isfinite(b.v[0]) && std::isfinite(b.v[1]) && std::isfinite(b.v[2]),
                      fmt::format("particle {} has a non-finite position, time or velocity", i));
            const auto& e = events[i];
            auto dir_ok = [](int d) { return d >= -1 && d <= 1; };
            bool ok = e.partner >= -1 && e.partner < n && e.partner != static_cast<int>(i) &&
                      (e.partner >= 0 || e.coll_t == kNever) && e.shift >= 0 && e.shift < 27 &&
                      e.cross_dim >= 0 && e.cross_dim < 3 && dir_ok(e.cross_dir) && !std::isnan(e.coll_t) &&
                      !std::isnan(e.cross_t);
            for (int d = 0; d < 3; ++d) ok = ok && dir_ok(e.face_dir[d]) && !std::isnan(e.face_t[d]);
            r.require(ok, fmt::format("the pending event of particle {} is out of range (partner {}, image code {}, "
                                      "crossing {} {})",
                                      i, e.partner, e.shift, e.cross_dim, e.cross_dir));
            r.require(cell[i] >= 0 && cell[i] < static_cast<int>(occ_.size()),
                      fmt::format("particle {} is in cell {}, outside the {} cells of this box", i, cell[i], occ_.size()));
        }
        for (std::size_t i = 0; i < n_; ++i) {
            // Streamed to now, the particle must lie in its cell (up to round-off).
            const auto& b = body_[i];
            int c[3];
            coords(cell[i], c);
            const double tol = 1e-6 * cw_;
            for (int d = 0; d < 3; ++d) {
                const double x = b.r[d] + b.v[d] * (now_ - b.t);
                r.require(x >= c[d] * cw_ - tol && x <= (c[d] + 1) * cw_ + tol,
                          fmt::format("particle {} lies outside its cell {} (coordinate {} = {} at t = {})", i, cell[i],
                                      d, x, now_));
            }
        }
        if constexpr (Rule::kTc)
            for (std::size_t i = 0; i < n_; ++i)
                r.require(!std::isnan(last_[i]), fmt::format("particle {} has a NaN last-collision time", i));
    }

    // A particle's pending event and its place in the cell grid: one cache line, so that a
    // touched particle costs one miss here (large systems wait on memory).
    struct alignas(64) Pending {
        double coll_t = kNever;
        double cross_t = kNever;
        double face_t[3] = {kNever, kNever, kNever}; // next face crossing per dimension
        int partner = -1;
        std::uint32_t partner_count = 0; // low bits of the partner's count at prediction
        int cell = 0;                    // index of the cell holding the particle
        std::int16_t cc[3] = {0, 0, 0};  // its coordinates (kMaxCellsPerSide bounds them)
        std::int8_t shift = 13;          // image offset code (single-cell mode), 13 = none
        std::int8_t cross_dim = 0, cross_dir = 0;
        std::int8_t face_dir[3] = {0, 0, 0};
    };
    static_assert(sizeof(Pending) == 64);

    // Checkpoint layouts of a particle and its pending event.
    struct SavedBody {
        Vec3 r;
        double t;
        Vec3 v;
    };
    struct SavedEvent {
        double coll_t;
        int partner, shift;
        std::uint64_t partner_count;
        double cross_t;
        int cross_dim, cross_dir;
        double face_t[3];
        int face_dir[3];
    };
    /// p's collision candidate is void: its partner has collided since the prediction.
    bool stale(const Pending& p) const { return static_cast<std::uint32_t>(body_[p.partner].count) != p.partner_count; }
    std::vector<std::uint64_t> counts() const {
        std::vector<std::uint64_t> c(n_);
        for (std::size_t i = 0; i < n_; ++i) c[i] = body_[i].count;
        return c;
    }

    double phys(double t_int) const { return t_off_ + lambda_ * t_int; }
    double to_internal(double t_phys) const { return (t_phys - t_off_) / lambda_; }
    double phys_energy() const { return energy_ * inv_lambda_ * inv_lambda_; }
    double translational_energy() const {
        double e = 0;
        if constexpr (Sizes::kActive) {
            for (std::size_t i = 0; i < n_; ++i) e += sizes_.mass[i] * norm2(body_[i].v);
        } else {
            for (const auto& b : body_) e += norm2(b.v);
        }
        return 0.5 * e;
    }
    /// The translational energy of i and j (reduced; with each mass in a mixture).
    double pair_translational(int i, int j) const {
        if constexpr (Sizes::kActive)
            return 0.5 * (sizes_.mass[i] * norm2(body_[i].v) + sizes_.mass[j] * norm2(body_[j].v));
        else
            return 0.5 * (norm2(body_[i].v) + norm2(body_[j].v));
    }
    /// The smallest cell width: one diameter, or the largest one of a mixture.
    double cell_reach() const {
        if constexpr (Sizes::kActive) return sizes_.max_diameter;
        else return 1.0;
    }
    void update_tc_clock() {
        if constexpr (Rule::kTc) tc_int_ = tc_phys_ / lambda_;
        sync_rule_scale();
    }
    // Rules with a physical velocity scale (elastic_below.hpp) follow the velocity rescalings.
    void sync_rule_scale() {
        if constexpr (requires { rule_.rescale(lambda_); }) rule_.rescale(lambda_);
    }

    // ----------------------------------------------------------------------- cell bookkeeping
    // Cell c holds occ_[c] particles, their indices in the block of kBlock_ ints at
    // cells_[c * kBlock_]. Blocks are read with fixed-width copies of kCopy = 4 slots (no
    // pointer chasing; the rest of a fuller cell behind a branch that even at phi = 0.4, 0.8
    // spheres a cell, is rarely taken; 8 slots cost 4-5 % more instructions); the block size
    // doubles when a cell overflows (4 slots at first: dense gases grow to 8 early, the
    // single-cell mode of tiny boxes further). (The occupancy as the block's first int was
    // measured no faster, at N = 1372 and 256000.)
    int* block(int c) { return &cells_[static_cast<std::size_t>(c) * kBlock_]; }
    const int* block(int c) const { return &cells_[static_cast<std::size_t>(c) * kBlock_]; }
    void clear_cells() { std::fill(occ_.begin(), occ_.end(), 0); }
    /// Puts i into the cell with coordinates (x, y, z) (kept per particle: no divisions later).
    void insert(int i, int x, int y, int z) {
        const int c = (z * nc_ + y) * nc_ + x;
        if (occ_[c] == kBlock_) grow_cells();
        block(c)[occ_[c]++] = i;
        Pending& p = ev_[i];
        p.cell = c;
        p.cc[0] = static_cast<std::int16_t>(x), p.cc[1] = static_cast<std::int16_t>(y), p.cc[2] = static_cast<std::int16_t>(z);
    }
    /// Takes i out of its cell; the cell's last particle fills the gap. (i is found by a search
    /// of the block, which is in cache by then: a slot index per particle would cost large
    /// systems a cache miss on the moved particle.)
    void remove(int i) {
        const int c = ev_[i].cell;
        int* b = block(c);
        const int last = --occ_[c];
        int k = 0;
        while (b[k] != i) ++k;
        b[k] = b[last];
    }
    void grow_cells() {
        const int old = kBlock_;
        BigVector<int> cells(occ_.size() * 2 * old + kCopy, 0);
        for (std::size_t c = 0; c < occ_.size(); ++c) std::copy_n(&cells_[c * old], old, &cells[c * 2 * old]);
        kBlock_ = 2 * old;
        ++kBlockShift_;
        cells_ = std::move(cells);
        size_scratch();
    }
    void size_scratch() {
        const std::size_t m = 27 * static_cast<std::size_t>(kBlock_) + kCopy;
        cand_.resize(m);
        code_.resize(m);
        cb_.resize(m);
        cc2_.resize(m);
        cd_.resize(m);
        cj_.resize(m);
    }
    /// A cell coordinate one cell past the box's faces, wrapped into it.
    int wrap_cell(int c) const { return c < 0 ? c + nc_ : c >= nc_ ? c - nc_ : c; }
    void coords(int c, int out[3]) const {
        out[0] = c % nc_;
        out[1] = (c / nc_) % nc_;
        out[2] = c / (nc_ * nc_);
    }
    void stream(int i) {
        body_[i].r += body_[i].v * (now_ - body_[i].t);
        body_[i].t = now_;
    }

    // ------------------------------------------------------------------------------ prediction
    /// The earliest collision of i (at ri, now) with a sphere in the 27 cells around its own
    /// (layer < 0) or in the layer of 9 that a crossing in dimension d, direction dir brought
    /// into its neighbourhood (layer = 2 d + (dir > 0)), if earlier than p's candidate. [lo, hi]
    /// are the same cells as offset ranges per dimension, for the test whether they stay inside
    /// the box (passed rather than derived from the layer: constants for the full scan, and
    /// deriving them here measured 3 % slower at N = 1372, phi 0.4, by changing what the
    /// compiler inlines). Ties go to the
    /// lower particle id, so the result depends neither on the order within the cells nor on
    /// the internal renumbering. Three branch-free passes: gather the candidates, keep the
    /// approaching pairs whose paths meet (b < 0, discriminant > 0), and solve for the contact
    /// time of those only. The cells are fixed index offsets from i's own, per place of that
    /// cell (inside the box or at its faces, wrapped: make_offsets()); scans that stay inside
    /// the box, most of them, need no image offsets (nor the kernel's offset loads).
    template <int N>
    void scan_block(int i, const Vec3& ri, const int lo[3], const int hi[3], int layer, Pending& p) {
        const std::int16_t* cc = ev_[i].cc;
        bool inside = true;
        for (int d = 0; d < 3; ++d) inside &= cc[d] + lo[d] >= 0 && cc[d] + hi[d] < nc_;
        int* __restrict cand = cand_.data();
        unsigned char* __restrict code = code_.data();
        const double(*shift)[4] = nullptr;
        int k;
        if (inside) {
            k = gather<false>(ev_[i].cell, offsets<N>(kInside, layer), codes<N>(layer));
        } else {
            const int place = place_of(cc);
            shift = shift_table_[place].row;
            k = gather<true>(ev_[i].cell, offsets<N>(place, layer), codes<N>(layer));
        }
        // i itself (dr = 0, or a whole period in the single-cell mode, and dv = 0) has b = 0,
        // so it pads the list to a multiple of the kernel's width.
        const int pad[4] = {i, i, i, i};
        std::memcpy(cand + k, pad, sizeof pad);
        std::memset(code + k, 13, 4);
        const Body& bi = body_[i];
        const double now = now_;
        const PairScanIn in{body_.data(), cand, code, shift, k, ri, bi.v, now};
        double* cb = cb_.data();
        double* cc2 = cc2_.data();
        double* cd = cd_.data();
        int* cj = cj_.data();
        int m;
        if constexpr (Sizes::kActive) m = sizes_.kernel(in, sizes_.radius.data(), sizes_.radius[i], {cb, cc2, cd, cj});
        else m = kernel_(in, {cb, cc2, cd, cj});
        double best_t = p.coll_t;
        int best = -1;
        int best_j = p.partner;
        for (int s = 0; s < m; ++s) {
            const int q = cj[s];
            const double t = now + contact_root(cb[q], cc2[q], cd[q]);
            const int j = cand[q];
            if (t < best_t || (t == best_t && best_j >= 0 && id_[j] < id_[best_j])) {
                best_t = t;
                best = q;
                best_j = j;
            }
        }
        if (best >= 0) {
            p.coll_t = best_t;
            p.partner = best_j;
            p.shift = inside ? 13 : code[best];
            p.partner_count = static_cast<std::uint32_t>(body_[best_j].count);
        }
    }
    /// Copies the particle indices of the cells at index offsets `off` from cell `center` into
    /// cand_; returns their number. Unrolled: the offsets are the same for every scan
    /// (make_offsets()). Where the scan reaches the box's faces (kImages), each candidate also
    /// gets the image code of its cell, from `image`.
    template <bool kImages, int N> int gather(int center, const int (&off)[N], const unsigned char (&image)[N]) {
        const int shift = kBlockShift_;
        const std::uint16_t* __restrict occ = occ_.data();
        const int* __restrict cells = cells_.data();
        int* __restrict cand = cand_.data();
        unsigned char* __restrict code = code_.data();
        int k = 0;
        for (int s = 0; s < N; ++s) {
            const int c = center + off[s];
            const int m = occ[c];
            const int* b = cells + (static_cast<std::size_t>(c) << shift);
            std::memcpy(cand + k, b, kCopy * sizeof(int));
            if constexpr (kImages) std::memset(code + k, image[s], kCopy);
            if (m > kCopy) [[unlikely]] {
                std::memcpy(cand + k + kCopy, b + kCopy, (m - kCopy) * sizeof(int));
                if constexpr (kImages) std::memset(code + k + kCopy, image[s], m - kCopy);
            }
            k += m;
        }
        return k;
    }
    /// A cell's place in the box: per dimension at the low face (0), inside (1) or at the high
    /// face (2), combined as (z * 3 + y) * 3 + x; kSingle in the single-cell mode.
    int place_of(const std::int16_t* cc) const {
        if (nc_ == 1) return kSingle;
        const int nc = nc_;
        auto side = [nc](int c) { return c == 0 ? 0 : c == nc - 1 ? 2 : 1; };
        return (side(cc[2]) * 3 + side(cc[1])) * 3 + side(cc[0]);
    }
    /// The cell index offsets of a scan (layer < 0: the full 27 cells; else the 9 cells that a
    /// crossing brings into the neighbourhood, layer = 2 d + (dir > 0)) from a cell at `place`.
    template <int N> const int (&offsets(int place, int layer) const)[N] {
        if constexpr (N == 27) return scan_[place].full;
        else return scan_[place].layer[layer];
    }
    template <int N> const unsigned char (&codes(int layer) const)[N] {
        if constexpr (N == 27) return code_full_;
        else return code_layer_[layer];
    }
    /// The scans' tables, per place of the scanning particle's cell: the cells' index offsets
    /// (wrapped at the faces) and, per image code (dz + 1) * 9 + (dy + 1) * 3 + dx + 1, the
    /// image offsets (x, y, z, 0); and each cell's image code, in the scans' order.
    void make_offsets() {
        scan_.assign(kSingle + 1, ScanOffsets{});
        shift_table_.assign(kSingle + 1, ShiftTable{});
        for (int place = 0; place <= kSingle; ++place) {
            const int side[3] = {place % 3, (place / 3) % 3, place / 9};
            // The wrap of offset o in dimension d: whole periods, in cells (nc) and in length.
            auto wraps = [&](int d, int o) {
                if (place == kSingle) return -o; // every offset is the same cell, a period away
                return side[d] == 0 && o < 0 ? 1 : side[d] == 2 && o > 0 ? -1 : 0;
            };
            auto offset = [&](int dx, int dy, int dz) {
                const int o[3] = {dx, dy, dz};
                int w[3];
                for (int d = 0; d < 3; ++d) w[d] = o[d] + wraps(d, o[d]) * nc_;
                return (w[2] * nc_ + w[1]) * nc_ + w[0];
            };
            for (int code = 0; code < 27; ++code) {
                const int o[3] = {code % 3 - 1, (code / 3) % 3 - 1, code / 9 - 1};
                for (int d = 0; d < 3; ++d) shift_table_[place].row[code][d] = -wraps(d, o[d]) * L_;
            }
            int k = 0;
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        scan_[place].full[k] = offset(dx, dy, dz);
                        code_full_[k++] = static_cast<unsigned char>((dz + 1) * 9 + (dy + 1) * 3 + dx + 1);
                    }
            for (int d = 0; d < 3; ++d)
                for (int dir = -1; dir <= 1; dir += 2) {
                    int lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
                    lo[d] = hi[d] = dir;
                    const int layer = 2 * d + (dir > 0);
                    k = 0;
                    for (int dz = lo[2]; dz <= hi[2]; ++dz)
                        for (int dy = lo[1]; dy <= hi[1]; ++dy)
                            for (int dx = lo[0]; dx <= hi[0]; ++dx) {
                                scan_[place].layer[layer][k] = offset(dx, dy, dz);
                                code_layer_[layer][k++] = static_cast<unsigned char>((dz + 1) * 9 + (dy + 1) * 3 + dx + 1);
                            }
                }
        }
    }
    void face(int i, int d, int cell_coord, Pending& p) const {
        const double lo = nc_ == 1 ? 0.0 : cell_coord * cw_, hi = nc_ == 1 ? L_ : (cell_coord + 1) * cw_;
        int dir;
        p.face_t[d] = body_[i].t + face_time(body_[i].r[d], body_[i].v[d], lo, hi, dir);
        p.face_dir[d] = static_cast<std::int8_t>(dir);
    }
    void pick_crossing(Pending& p) const {
        int d = 0;
        if (p.face_t[1] < p.face_t[d]) d = 1;
        if (p.face_t[2] < p.face_t[d]) d = 2;
        p.cross_t = p.face_t[d];
        p.cross_dim = d;
        p.cross_dir = p.face_dir[d];
    }
    /// All three face times (after a velocity change).
    void predict_crossing(int i, Pending& p) const {
        for (int d = 0; d < 3; ++d) face(i, d, p.cc[d], p);
        pick_crossing(p);
    }
    void schedule(int i) { queue_.update(i, std::min(ev_[i].coll_t, ev_[i].cross_t)); }
    void predict_full(int i) {
        Pending& p = ev_[i];
        p.coll_t = kNever;
        p.partner = -1;
        const Vec3 ri = body_[i].r + body_[i].v * (now_ - body_[i].t);
        static constexpr int lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
        if constexpr (Boundary::kActive) {
            if (at_sliding_face(p)) scan_sheared(i, ri, p);
            else scan_block<27>(i, ri, lo, hi, -1, p);
        } else {
            scan_block<27>(i, ri, lo, hi, -1, p);
        }
        predict_crossing(i, p);
        schedule(i);
    }
    /// Shear: whether the cell of p touches the sliding boundary (y = 0 or L).
    bool at_sliding_face(const Pending& p) const { return p.cc[1] == 0 || p.cc[1] == nc_ - 1; }
    /// The scan of a cell at the sliding boundary (theory.md 12.1): the 18 cells on its side as in
    /// scan_block (periodic in x and z), and across the boundary, in the layer at the other face, the
    /// 4 x 3 cells that the image k periods up (k = +1 above the top, -1 below the bottom, offset k o)
    /// brings within one cell of this one while the offset stays in [s w, (s + 1) w), s = slides mod
    /// nc: x cells cx - 2 - s .. cx + 1 - s above, cx - 1 + s .. cx + 2 + s below. An image's position
    /// is r_j + k (o, L, 0) and its velocity v_j + k J x. The slide event that moves s renews these
    /// scans (slide()). Scalar, as it concerns 2/nc of the particles; ties by id as in scan_block.
    void scan_sheared(int i, const Vec3& ri, Pending& p) {
        const std::int16_t* cc = ev_[i].cc;
        const double o = boundary_.offset(now_), jump = boundary_.jump();
        const int s = static_cast<int>(shear_.slides % static_cast<std::uint64_t>(nc_));
        const Vec3 vi = body_[i].v;
        double best_t = p.coll_t;
        int best_j = p.partner;
        auto consider = [&](int c, int up) {
            const int* b = block(c);
            for (int q = 0, m = occ_[c]; q < m; ++q) {
                const int j = b[q];
                if (j == i) continue;
                const Body& bj = body_[j];
                Vec3 dr = bj.r + bj.v * (now_ - bj.t) - ri;
                Vec3 dv = bj.v - vi;
                dr.y += up * L_;
                dr.x += up * o;
                dv.x += up * jump;
                dr.x -= L_ * std::nearbyint(dr.x / L_);
                dr.z -= L_ * std::nearbyint(dr.z / L_);
                const double t = now_ + contact_time(dr, dv, 1.0);
                if (t < best_t || (t == best_t && best_j >= 0 && id_[j] < id_[best_j])) {
                    best_t = t;
                    best_j = j;
                }
            }
        };
        for (int dz = -1; dz <= 1; ++dz) {
            const int z = wrap_cell(cc[2] + dz);
            for (int dy = -1; dy <= 1; ++dy) {
                const int y = cc[1] + dy;
                if (y >= 0 && y < nc_) {
                    for (int dx = -1; dx <= 1; ++dx) consider((z * nc_ + y) * nc_ + wrap_cell(cc[0] + dx), 0);
                    continue;
                }
                const int up = y < 0 ? -1 : 1, yy = y < 0 ? nc_ - 1 : 0;
                for (int dx = -2; dx <= 1; ++dx) {
                    const int x = up > 0 ? cc[0] + dx - s : cc[0] - dx + s;
                    consider((z * nc_ + yy) * nc_ + ((x % nc_) + nc_) % nc_, up);
                }
            }
        }
        if (best_j >= 0 && (best_t < p.coll_t || best_j != p.partner)) {
            p.coll_t = best_t;
            p.partner = best_j;
            p.shift = 13;
            p.partner_count = static_cast<std::uint32_t>(body_[best_j].count);
        }
    }
    /// Shear: the time of slide k, when the image offset J t passes k cell widths (next_slide caches
    /// that of the next one).
    double slide_time(std::uint64_t k) const { return static_cast<double>(k) * cw_ / boundary_.jump(); }
    /// Shear: the image offset has passed a multiple of the cell width, so the band of cells across
    /// the sliding boundary has moved by one for every cell of the two face layers; their
    /// particles' predictions are renewed (a slide changes no velocity: others' predictions of
    /// them stay valid).
    void slide() {
        now_ = shear_.next_slide;
        ++shear_.slides;
        shear_.next_slide = slide_time(shear_.slides + 1);
        ++stats_.events;
        for (const int y : {0, nc_ - 1})
            for (int z = 0; z < nc_; ++z)
                for (int x = 0; x < nc_; ++x) {
                    const int c = (z * nc_ + y) * nc_ + x;
                    for (int q = 0; q < occ_[c]; ++q) predict_full(block(c)[q]);
                }
    }

    // ---------------------------------------------------------------------------------- events
    /// The time of the next event: the queue's, or an earlier kick of the forcing.
    double next_time() const {
        if constexpr (Forcing::kActive) return std::min(queue_.top_time(), forcing_.next);
        else if constexpr (Boundary::kActive) return std::min(queue_.top_time(), shear_.next_slide);
        else return queue_.top_time();
    }
    void process_one() {
        if constexpr (Forcing::kActive) {
            if (forcing_.next < queue_.top_time()) {
                kick();
                return;
            }
        }
        if constexpr (Boundary::kActive) {
            if (shear_.next_slide < queue_.top_time()) {
                slide();
                return;
            }
        }
        if (!prefetch_) {
            process_event();
            return;
        }
        // Large systems wait on memory. The next events are usually those of the heap's next
        // entries, so their data are fetched in stages: the records of the event two ahead, the
        // cells and the partner of the event one ahead (its record arrived during this event),
        // and, after this event, the spheres in those cells.
        const auto [next, after] = queue_.upcoming();
        if (after >= 0) {
            __builtin_prefetch(&body_[after]);
            __builtin_prefetch(&ev_[after]);
            __builtin_prefetch(queue_.entry_address(after));
        }
        if (next >= 0) {
            prefetch_cells(next, crossing_next(next));
            const int partner = ev_[next].partner;
            if (!crossing_next(next) && partner >= 0) {
                __builtin_prefetch(&body_[partner]);
                __builtin_prefetch(&ev_[partner]);
                __builtin_prefetch(queue_.entry_address(partner));
            }
        }
        process_event();
        // The spheres around the real next event's particle (usually `next`, whose cells are here).
        const int top = queue_.top();
        prefetch_neighbours(top, crossing_next(top));
    }
    /// Calls f(c) for every cell that i's next event reads (crossing: whether that is a cell
    /// crossing): for a collision the 27 around i, for a crossing the cell left, the cell
    /// entered and the layer of 9 beyond it.
    template <class F> void for_scan_cells(int i, bool crossing, F f) const {
        if (nc_ == 1) return;
        const Pending& p = ev_[i];
        if (!crossing) {
            for (const int off : offsets<27>(place_of(p.cc), -1)) f(p.cell + off);
            return;
        }
        const int d = p.cross_dim;
        std::int16_t cc[3] = {p.cc[0], p.cc[1], p.cc[2]};
        cc[d] = static_cast<std::int16_t>(wrap_cell(cc[d] + p.cross_dir));
        const int entered = (cc[2] * nc_ + cc[1]) * nc_ + cc[0];
        f(p.cell);
        f(entered);
        for (const int off : offsets<9>(place_of(cc), 2 * d + (p.cross_dir > 0))) f(entered + off);
    }
    /// Whether i's pending event is a cell crossing (else a collision, valid or not).
    bool crossing_next(int i) const { return ev_[i].cross_t < ev_[i].coll_t; }
    void prefetch_cells(int i, bool crossing) const {
        for_scan_cells(i, crossing, [this](int c) {
            __builtin_prefetch(&occ_[c]);
            __builtin_prefetch(block(c));
        });
    }
    /// The spheres in the cells of i's next event (the cells are in cache by now).
    void prefetch_neighbours(int i, bool crossing) const {
        for_scan_cells(i, crossing, [this](int c) {
            const int* b = block(c);
            for (int k = 0, m = occ_[c]; k < m; ++k) __builtin_prefetch(&body_[b[k]]);
        });
    }
    void process_event() {
        const int i = queue_.top();
        const double t = queue_.top_time();
        if (!(t < kNever)) throw PhysicsError("edmd: no event left to process (all particles at rest?)");
        now_ = t;
        ++stats_.events;
        Pending& p = ev_[i];
        if (!crossing_next(i)) {
            if (stale(p)) {
                ++stats_.invalid;
                predict_full(i);
                return;
            }
            collide(i, p.partner, p.shift);
        } else {
            cross(i);
        }
    }

    void collide(int i, int j, int shift_code) {
        // j's neighbourhood is partly outside i's: fetched while i's is scanned.
        if (prefetch_) prefetch_cells(j, false);
        stream(i);
        stream(j);
        Vec3 dr;
        [[maybe_unused]] int up = 0; // shear: j's image is this many periods up
        if constexpr (Boundary::kActive) {
            (void)shift_code;
            dr = body_[j].r - body_[i].r;
            up = boundary_.minimum_image(dr, boundary_.offset(now_));
        } else if (nc_ == 1) {
            const Vec3 s{((shift_code % 3) - 1) * L_, (((shift_code / 3) % 3) - 1) * L_, ((shift_code / 9) - 1) * L_};
            dr = body_[j].r + s - body_[i].r;
        } else {
            dr = box_.minimum_image(body_[j].r - body_[i].r);
        }
        const Vec3 n = dr * (-1.0 / norm(dr));
        Vec3* wi = nullptr;
        Vec3* wj = nullptr;
        if constexpr (Rule::kRotation) {
            wi = &w_[i];
            wj = &w_[j];
        }
        [[maybe_unused]] const double tr_before = pair_translational(i, j);
        [[maybe_unused]] Vec3 vi_before;
        [[maybe_unused]] double shifted_before = 0.0;
        if constexpr (Boundary::kActive) {
            // The collision in the frame of j's image (v_j + up J x): momentum exchange is frame-free.
            vi_before = body_[i].v;
            if (up != 0) {
                body_[j].v.x += up * boundary_.jump();
                shifted_before = pair_translational(i, j);
            }
        }
        Outcome o;
        if constexpr (Sizes::kActive) {
            // Unequal spheres (collision_rule.hpp): the rule's virial is per unit contact distance.
            const std::size_t pair = sizes_.table.pair_index(sizes_.species[i], sizes_.species[j]);
            PairMasses pm;
            if constexpr (Rule::kRotation)
                pm = PairMasses::rough(sizes_.mass[i], sizes_.mass[j], sizes_.radius[i], sizes_.radius[j],
                                       sizes_.table.restitution[pair], sizes_.table.friction[pair], kSolidSphereQ);
            else
                pm = PairMasses::of(sizes_.mass[i], sizes_.mass[j], sizes_.table.restitution[pair]);
            pm.pair = pair;
            if constexpr (Rule::kTc) {
                const bool recent = now_ - last_[i] < tc_int_ || now_ - last_[j] < tc_int_;
                o = rule_.collide(body_[i].v, body_[j].v, wi, wj, n, pm, recent);
                last_[i] = now_;
                last_[j] = now_;
            } else {
                o = rule_.collide(body_[i].v, body_[j].v, wi, wj, n, pm);
            }
            o.virial *= sizes_.radius[i] + sizes_.radius[j];
            ++sizes_.pair_collisions[pair];
        } else if constexpr (Rule::kTc) {
            const bool recent = now_ - last_[i] < tc_int_ || now_ - last_[j] < tc_int_;
            o = rule_.collide(body_[i].v, body_[j].v, wi, wj, n, recent);
            last_[i] = now_;
            last_[j] = now_;
        } else {
            o = rule_.collide(body_[i].v, body_[j].v, wi, wj, n);
        }
        if constexpr (Boundary::kActive) {
            // The pressure tensor's collisional part r_ij (x) impulse_i, r_ij = -dr (theory.md 12.3); the
            // boundary's work is the box-frame energy change less that in the image's frame (12.2).
            const Vec3 dp = body_[i].v - vi_before;
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) shear_.stress[3 * a + b] -= dr[a] * dp[b];
            if (up != 0) {
                const double shifted_after = pair_translational(i, j);
                body_[j].v.x -= up * boundary_.jump();
                shear_.work += (pair_translational(i, j) - tr_before) - (shifted_after - shifted_before);
            }
        }
        ++body_[i].count;
        ++body_[j].count;
        ++stats_.collisions;
        // energy_ tracks the translational energy (it sets the time scale for rescaling).
        if constexpr (Rule::kRotation || Boundary::kActive) energy_ += pair_translational(i, j) - tr_before;
        else energy_ -= o.energy_loss;
        stats_.dissipated += o.energy_loss * inv_lambda_ * inv_lambda_;
        if (opt_.virial) {
            const double vir = o.virial * inv_lambda_;
            virial_interval_ += vir;
            stats_.virial_total += vir;
        }
        if (log_) log_->push_back({phys(now_), id_[i], id_[j]});
        predict_full(i);
        if (prefetch_) prefetch_neighbours(j, false);
        predict_full(j);
        after_collision();
    }

    /// One pair kick of the white-noise thermostat (forcing.hpp): like a collision, it changes two
    /// velocities, so only their predictions are renewed (others that named them go stale).
    void kick() {
        now_ = forcing_.next;
        forcing_.next += forcing_.interval;
        ++stats_.events;
        auto& rng = forcing_.rng;
        const auto [i, j] = forcing_.next_pair();
        stream(i);
        stream(j);
        const double s = forcing_.sigma;
        const double x = s * rng.normal(), y = s * rng.normal(), z = s * rng.normal();
        const Vec3 d{x, y, z};
        const double before = 0.5 * (norm2(body_[i].v) + norm2(body_[j].v));
        body_[i].v += d;
        body_[j].v -= d;
        const double gain = 0.5 * (norm2(body_[i].v) + norm2(body_[j].v)) - before;
        energy_ += gain;
        forcing_.injected += gain;
        ++body_[i].count;
        ++body_[j].count;
        predict_full(i);
        predict_full(j);
    }

    void cross(int i) {
        stream(i);
        ++stats_.crossings;
        Pending& p = ev_[i];
        const int d = p.cross_dim, dir = p.cross_dir;
        if (nc_ == 1) {
            // Single cell: the crossing is a wrap. It counts as a state change so that pending
            // predictions made with the old image are discarded.
            if (dir > 0) {
                body_[i].r[d] = 0.0;
                ++image_[i][d];
            } else {
                body_[i].r[d] = L_;
                --image_[i][d];
            }
            ++body_[i].count;
            predict_full(i);
            return;
        }
        int cc[3] = {p.cc[0], p.cc[1], p.cc[2]};
        int c = cc[d] + dir;
        if constexpr (Boundary::kActive) {
            if (d == 1 && (c < 0 || c >= nc_)) {
                cross_sliding(i, dir);
                return;
            }
        }
        if (c < 0) {
            c = nc_ - 1;
            body_[i].r[d] = L_;
            --image_[i][d];
        } else if (c >= nc_) {
            c = 0;
            body_[i].r[d] = 0.0;
            ++image_[i][d];
        } else {
            body_[i].r[d] = dir > 0 ? c * cw_ : (c + 1) * cw_;
        }
        cc[d] = c;
        remove(i);
        insert(i, cc[0], cc[1], cc[2]);
        if (p.partner >= 0 && stale(p)) {
            predict_full(i);
            return;
        }
        if constexpr (Boundary::kActive) {
            if (at_sliding_face(p)) { // its neighbourhood reaches across the sliding boundary
                predict_full(i);
                return;
            }
        }
        // Only the layer of 9 cells that entered the neighbourhood is new.
        int lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
        lo[d] = hi[d] = dir;
        scan_block<9>(i, body_[i].r, lo, hi, 2 * d + (dir > 0), p);
        // The velocity is unchanged: only the face time in the crossed dimension is new.
        face(i, d, c, p);
        pick_crossing(p);
        schedule(i);
    }

    /// Shear: i leaves through y = L (dir > 0) or y = 0 and re-enters at the other face, moved along x
    /// by the image offset and its v_x by the velocity jump (theory.md 12.1); the kinetic energy this
    /// changes is the boundary's work. Its velocity changed: others' predictions of it go stale.
    void cross_sliding(int i, int dir) {
        Body& b = body_[i];
        const double vx = b.v.x;
        b.r.y = dir > 0 ? 0.0 : L_; // exactly at the face it enters
        boundary_.move_along(b.r, b.v, dir > 0 ? -1 : 1, boundary_.offset(now_), image_[i]);
        const double de = 0.5 * (b.v.x * b.v.x - vx * vx);
        energy_ += de;
        shear_.work += de;
        ++b.count;
        const auto xc = cell_coords(b.r);
        remove(i);
        insert(i, xc[0], dir > 0 ? 0 : nc_ - 1, ev_[i].cc[2]);
        predict_full(i);
    }

    // ---------------------------------------------------- rescaling and collapse detection
    void after_collision() {
        if (opt_.rescale_threshold > 0 && energy_ < opt_.rescale_threshold * energy_ref_ && energy_ > 0)
            rescale();
        const std::uint64_t window = std::max<std::uint64_t>(10 * n_, 10000);
        if (stats_.collisions - window_start_ >= window) {
            check_collapse(window);
            if (n_ >= kReorderThreshold && stats_.collisions % (2 * window) < window) reorder();
        }
    }

    std::array<int, 3> cell_coords(const Vec3& r) const {
        auto c = [&](double x) { return std::clamp(static_cast<int>(x / cw_), 0, nc_ - 1); };
        return {c(r.x), c(r.y), c(r.z)};
    }
    int cell_of(const Vec3& r) const {
        const auto c = cell_coords(r);
        return (c[2] * nc_ + c[1]) * nc_ + c[0];
    }

    /// Renumbers the particles internally in cell order, so that neighbours sit close in
    /// memory (large systems are otherwise bound by cache misses); id_ maps back to the user's
    /// numbering for every output. Streams everyone to now and predicts all events afresh.
    void reorder() {
        for (std::size_t i = 0; i < n_; ++i) stream(static_cast<int>(i));
        std::vector<int> key(n_);
        for (std::size_t i = 0; i < n_; ++i) key[i] = cell_of(body_[i].r);
        const auto order = order_by_key(key);
        permute(order, body_, image_, window_counts_, id_, w_, last_, fixed_spin_);
        if constexpr (Sizes::kActive) sizes_.arrange(id_);
        if constexpr (Forcing::kActive) forcing_.renumber(order);
        clear_cells();
        for (std::size_t i = 0; i < n_; ++i) {
            const auto c = cell_coords(body_[i].r);
            insert(static_cast<int>(i), c[0], c[1], c[2]);
        }
        for (std::size_t i = 0; i < n_; ++i) predict_full(static_cast<int>(i));
    }

    void rescale() {
        for (std::size_t i = 0; i < n_; ++i) stream(static_cast<int>(i));
        // The total momentum is zero exactly but carries round-off, ~1e-16 of the initial thermal
        // momentum, which collisions conserve while the thermal speed decays: after ~30 decades of
        // energy the centre-of-mass motion would dominate and the gas would stop colliding.
        // Removing it here changes velocities at the round-off level only.
        Vec3 mean{};
        if constexpr (Sizes::kActive) { // the centre-of-mass velocity
            double total = 0.0;
            for (std::size_t i = 0; i < n_; ++i) {
                mean += body_[i].v * sizes_.mass[i];
                total += sizes_.mass[i];
            }
            mean *= 1.0 / total;
        } else {
            for (const auto& b : body_) mean += b.v;
            mean *= 1.0 / static_cast<double>(n_);
        }
        for (auto& b : body_) b.v -= mean;
        energy_ = translational_energy();
        const double s = std::sqrt(energy0_ / energy_);
        for (auto& b : body_) b.v *= s;
        if constexpr (Rule::kRotation)
            for (auto& w : w_) w *= s;
        if constexpr (Rule::kTc)
            for (auto& l : last_) l = (l - now_) / s;
        t_off_ = phys(now_);
        lambda_ *= s;
        inv_lambda_ = 1.0 / lambda_;
        now_ = 0.0;
        for (auto& b : body_) b.t = 0.0;
        energy_ = translational_energy();
        energy_ref_ = energy_;
        update_tc_clock();
        queue_.reset(n_, 0.0); // the internal clock restarts
        for (std::size_t i = 0; i < n_; ++i) predict_full(static_cast<int>(i));
        ++stats_.rescalings;
        window_start_ = stats_.collisions;
        window_time_ = 0.0;
        window_counts_ = counts();
        window_sqrt_t_ = std::sqrt(2.0 * energy_ / (3.0 * n_));
    }

    void check_collapse(std::uint64_t window) {
        const double elapsed = now_ - window_time_;
        const double sqrt_t = std::sqrt(std::max(2.0 * energy_ / (3.0 * n_), 0.0));
        const double mean_sqrt_t = 0.5 * (sqrt_t + window_sqrt_t_);
        double enskog;
        if constexpr (Sizes::kActive) enskog = sizes_.rate_coefficient * mean_sqrt_t; // BMCSL Enskog rate, linear in sqrt(T)
        else enskog = theory::enskog_rate(nu_, 1.0, 1.0, mean_sqrt_t * mean_sqrt_t);
        const double expected = 0.5 * static_cast<double>(n_) * enskog * elapsed;
        const double ratio = expected > 0 ? static_cast<double>(window) / expected : kNever;
        if (ratio > opt_.collapse_rate_ratio) {
            std::vector<std::pair<std::uint64_t, int>> busy(n_);
            for (std::size_t i = 0; i < n_; ++i) busy[i] = {body_[i].count - window_counts_[i], id_[i]};
            std::partial_sort(busy.begin(), busy.begin() + std::min<std::size_t>(4, n_), busy.end(),
                              std::greater<>());
            std::string who;
            for (std::size_t k = 0; k < std::min<std::size_t>(4, n_); ++k)
                who += fmt::format("{}{} ({} collisions)", k ? ", " : "", busy[k].second, busy[k].first);
            // In the user's units: seconds and collisions per particle (the engine's own clock is
            // reduced and rescaled).
            const double mft_s = enskog > 0 ? lambda_ * t_unit_ / enskog : kNever; // current mean free time
            const std::string rate = std::isfinite(ratio) ? fmt::format("{:.3g} times", ratio)
                                                          : std::string("infinitely many times (all at one instant)");
            throw PhysicsError(fmt::format(
                "inelastic collapse at t = {:.6g} s: {} collisions ({:.3g} per particle) within the last {:.3g} s, "
                "{} the Enskog rate at the current temperature (limit edmd.collapse_rate_ratio = {}); busiest "
                "particles: {}. Use the TC model: --set edmd.tc=<a contact duration in s>, e.g. {:.2g} (1e-4 "
                "current mean free times) or the soft spheres' contact duration (softdem check prints t_c)",
                phys(now_) * t_unit_, window, 2.0 * static_cast<double>(window) / static_cast<double>(n_),
                elapsed * lambda_ * t_unit_, rate, opt_.collapse_rate_ratio, who, 1e-4 * mft_s));
        }
        window_start_ = stats_.collisions;
        window_time_ = now_;
        window_counts_ = counts();
        window_sqrt_t_ = sqrt_t;
    }

    // ------------------------------------------------------------------------------- sampling
    void fill_scratch(double t_int, std::vector<Vec3>& pos, std::vector<Vec3>& vel, std::vector<Vec3>& ang,
                      std::vector<std::array<std::int32_t, 3>>& img) const {
        pos.resize(n_);
        vel.resize(n_);
        img.resize(n_);
        for (std::size_t i = 0; i < n_; ++i) {
            const int id = id_[i];
            Vec3 x = body_[i].r + body_[i].v * (t_int - body_[i].t);
            img[id] = image_[i];
            for (int d = 0; d < 3; ++d) img[id][d] += box_.wrap(x[d]);
            pos[id] = x;
            vel[id] = body_[i].v * inv_lambda_;
        }
        if constexpr (Rule::kRotation) {
            ang.resize(n_);
            for (std::size_t i = 0; i < n_; ++i) ang[id_[i]] = w_[i] * inv_lambda_;
        } else {
            ang.resize(fixed_spin_.size());
            for (std::size_t i = 0; i < fixed_spin_.size(); ++i) ang[id_[i]] = fixed_spin_[i];
        }
    }

    void sample(RunSetup& setup, double t_phys, bool final_sample) {
        const auto timing = setup.sampler.timer(); // streaming the state is part of a sample's cost
        fill_scratch(to_internal(t_phys), pos_s_, vel_s_, ang_s_, img_s_);
        EngineCounters c;
        c.events = stats_.events;
        c.collisions = stats_.collisions;
        c.dissipated_energy = stats_.dissipated;
        if constexpr (Forcing::kActive) c.injected_energy = forcing_.injected;
        c.virial = virial_interval_;
        if constexpr (Sizes::kActive) c.pair_collisions = sizes_.pair_collisions;
        if constexpr (Boundary::kActive) {
            c.injected_energy = shear_.work;
            c.stress = shear_.stress;
        }
        if (setup.sampler.take(t_phys, pos_s_, vel_s_, ang_s_, img_s_, L_, c, final_sample)) {
            virial_interval_ = 0.0; // a tally between samples leaves the interval running
            if constexpr (Boundary::kActive) shear_.stress = {};
        }
    }

    static constexpr std::size_t kReorderThreshold = 20000; // below, everything is in cache
    static constexpr double kCellOccupancy = 0.35;
    static constexpr int kMaxCellsPerSide = 1290; // cell indices fit an int, coordinates an int16
    Rule rule_;
    Options opt_;
    [[no_unique_address]] Forcing forcing_;
    [[no_unique_address]] Sizes sizes_;
    [[no_unique_address]] Boundary boundary_;
    [[no_unique_address]] std::conditional_t<Boundary::kActive, ShearTally, NoShearTally> shear_;
    std::size_t n_;
    PeriodicBox box_;
    double L_, nu_, t_unit_; // t_unit_: s per reduced time unit d/v0 (messages)
    BigVector<Body> body_;
    std::vector<Vec3> w_, fixed_spin_;
    std::vector<double> last_;
    std::vector<int> id_; // internal index -> user's particle id
    std::vector<std::array<std::int32_t, 3>> image_;
    int nc_ = 1;
    double cw_ = 1.0;
    static constexpr int kCopy = 4; // slots copied per cell without a branch
    bool prefetch_ = false; // large systems: fetch the next event's data ahead
    PairKernel kernel_ = best_pair_kernel();
    int kBlock_ = 4; // particle indices per cell block (4: 16 bytes a cell; grows on overflow)
    int kBlockShift_ = 2; // its base-2 logarithm
    // The scans' tables (make_offsets()), per place of a cell (place_of()).
    static constexpr int kInside = 13, kSingle = 27;
    struct ScanOffsets {
        int full[27];
        int layer[6][9];
    };
    struct alignas(32) ShiftTable {
        double row[27][4]; // image offset (x, y, z, 0) per image code
    };
    std::vector<ScanOffsets> scan_;
    std::vector<ShiftTable> shift_table_;
    unsigned char code_full_[27] = {}, code_layer_[6][9] = {};
    BigVector<int> cells_;
    BigVector<std::uint16_t> occ_;
    std::vector<int> cand_, cj_;           // scan scratch: candidate indices, survivors
    std::vector<unsigned char> code_;      // image code of each candidate
    std::vector<double> cb_, cc2_, cd_;    // b, c, discriminant of the survivors
    BigVector<Pending> ev_;
    CalendarQueue queue_;
    double now_ = 0.0, t_off_ = 0.0, lambda_ = 1.0, inv_lambda_ = 1.0;
    double energy_ = 0.0, energy0_ = 0.0, energy_ref_ = 0.0;
    double tc_phys_ = 0.0, tc_int_ = 0.0;
    double virial_interval_ = 0.0;
    Stats stats_;
    std::vector<CollisionRecord>* log_ = nullptr;
    std::uint64_t window_start_ = 0;
    double window_time_ = 0.0, window_sqrt_t_ = 0.0;
    std::vector<std::uint64_t> window_counts_;
    std::vector<Vec3> pos_s_, vel_s_, ang_s_;
    std::vector<std::array<std::int32_t, 3>> img_s_;
};

} // namespace gg::edmd
