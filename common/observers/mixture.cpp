// The observers of mixtures (docs/theory.md 11): the energy, collision and pressure observers
// with each sphere's mass, per-species temperatures, and collisions and contact values per pair
// of species. Chosen by the factories of energy.cpp and distributions.cpp for [[species]]
// scenes, so that the observers of equal spheres stay as they were.
#include "observers/observers.hpp"

#include <cmath>
#include <numbers>

#include "analysis/mixture.hpp"
#include "cell_list.hpp"
#include "observers/velocity_block.hpp"
#include "species.hpp"

namespace gg::observers {
namespace {

/// Per-species sums of one sample: the centre-of-mass velocity U of the whole gas, each
/// species' sum of m |v - U|^2, and the gas's.
struct SpeciesSums {
    std::vector<double> sum_m_u2; // per species
    double raw = 0.0;             // sum m |v|^2
    double total = 0.0;           // sum m |v - U|^2
};
SpeciesSums species_sums(const SpeciesTable& t, std::span<const Vec3> velocity) {
    SpeciesSums s;
    s.sum_m_u2.assign(t.size(), 0.0);
    Vec3 p{};
    double mass = 0.0;
    for (std::size_t i = 0; i < velocity.size(); ++i) {
        const double m = t.mass[static_cast<std::size_t>(t.of[i])];
        p += velocity[i] * m;
        mass += m;
    }
    const Vec3 u = p * (1.0 / mass);
    for (std::size_t i = 0; i < velocity.size(); ++i) {
        const auto k = static_cast<std::size_t>(t.of[i]);
        const double m = t.mass[k];
        const double e = m * norm2(velocity[i] - u);
        s.sum_m_u2[k] += e;
        s.total += e;
        s.raw += m * norm2(velocity[i]);
    }
    return s;
}

class MixtureEnergy final : public Observer {
public:
    explicit MixtureEnergy(const Scene& s) : units_(s.units()), table_(species_table(s)), rough_(s.rough()) {}
    std::string_view name() const override { return "energy"; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        const SpeciesSums sums = species_sums(table_, c.velocity);
        const double n = static_cast<double>(c.velocity.size());
        const double e_unit = units_.energy();
        const double e_tr = 0.5 * sums.raw * e_unit;
        const double t = c.time * units_.time();
        const double diss = c.counters.dissipated_energy * e_unit;
        // Rotation (rough mixtures): each species' sum of I_k |w|^2, I_k = m_k d_k^2/10.
        std::vector<double> rot(table_.size(), 0.0);
        double rot_total = 0.0;
        for (std::size_t i = 0; i < c.angular_velocity.size(); ++i) {
            const auto k = static_cast<std::size_t>(table_.of[i]);
            rot[k] += table_.inertia(k) * norm2(c.angular_velocity[i]);
        }
        for (double x : rot) rot_total += x;
        const double e_rot = 0.5 * rot_total * e_unit;
        sink.scalar("kinetic_energy_translational", c.step, t, e_tr, "J");
        sink.scalar("kinetic_energy_rotational", c.step, t, e_rot, "J");
        sink.scalar("kinetic_energy_total", c.step, t, e_tr + e_rot, "J");
        sink.scalar("temperature_translational", c.step, t, sums.total / (3.0 * n) * e_unit, "J");
        sink.scalar("temperature_rotational", c.step, t, rot_total / (3.0 * n) * e_unit, "J");
        sink.scalar("dissipated_energy", c.step, t, diss, "J");
        const double stored = c.counters.contact_energy * e_unit; // softdem's springs (0 in edmd)
        sink.scalar("contact_energy", c.step, t, stored, "J");
        sink.scalar("energy_balance", c.step, t, e_tr + e_rot + stored + diss, "J");
        std::vector<double> temp(table_.size());
        for (std::size_t k = 0; k < table_.size(); ++k)
            temp[k] = sums.sum_m_u2[k] / (3.0 * static_cast<double>(table_.count[k])) * e_unit;
        sink.vector("temperature_species", c.step, t, temp, "J");
        if (table_.size() == 2) sink.scalar("temperature_ratio", c.step, t, temp[0] > 0.0 ? temp[1] / temp[0] : 0.0, "");
        if (rough_) {
            for (std::size_t k = 0; k < table_.size(); ++k)
                rot[k] *= e_unit / (3.0 * static_cast<double>(table_.count[k]));
            sink.vector("temperature_rotational_species", c.step, t, rot, "J");
        }
    }

private:
    Units units_;
    SpeciesTable table_;
    bool rough_;
};

/// Collisions, the rate per particle against the mixture's Enskog rate (BMCSL), and per pair of
/// species the cumulative count and the contact value that the interval's count implies:
/// chi_ij = (collisions per volume and time) / (the Enskog rate with chi = 1 at the species'
/// temperatures) (theory.md 11.2), the temperatures' square-root factor averaged over the
/// interval's two ends.
class MixtureCollisions final : public Observer {
public:
    explicit MixtureCollisions(const Scene& s)
        : units_(s.units()), table_(species_table(s)), n_(static_cast<double>(s.particles.count)) {
        last_pairs_.assign(table_.pairs(), 0.0);
        last_root_.assign(table_.pairs(), 0.0);
    }
    std::string_view name() const override { return "collisions"; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        const double t = c.time * units_.time();
        const auto coll = static_cast<double>(c.counters.collisions);
        sink.scalar("collisions", c.step, t, coll, "");
        sink.scalar("collisions_per_particle", c.step, t, 2.0 * coll / n_, "");
        const SpeciesSums sums = species_sums(table_, c.velocity);
        const double volume = c.box_side * c.box_side * c.box_side;
        std::vector<theory::MixtureSpecies> mix;
        std::vector<double> temp(table_.size());
        for (std::size_t k = 0; k < table_.size(); ++k) {
            mix.push_back({static_cast<double>(table_.count[k]) / volume, table_.diameter[k], table_.mass[k]});
            temp[k] = sums.sum_m_u2[k] / (3.0 * static_cast<double>(table_.count[k]));
        }
        const double sqrt_temp = std::sqrt(sums.total / (3.0 * n_));
        double rate = 0.0, ratio = 0.0;
        if (c.interval > 0.0) {
            rate = 2.0 * (coll - last_) / (n_ * c.interval);
            const double s = 0.5 * (sqrt_temp + last_sqrt_temp_);
            const double enskog = theory::mixture_collision_rate(mix, s * s);
            ratio = enskog > 0.0 ? rate / enskog : 0.0;
        }
        sink.scalar("collision_rate", c.step, t, rate / units_.time(), "s-1");
        sink.scalar("collision_rate_enskog_ratio", c.step, t, ratio, "");
        std::vector<double> counts(table_.pairs()), chi(table_.pairs(), 0.0);
        const int k = static_cast<int>(table_.size());
        for (int i = 0; i < k; ++i)
            for (int j = i; j < k; ++j) {
                const std::size_t p = table_.pair_index(i, j);
                counts[p] = p < c.counters.pair_collisions.size() ? static_cast<double>(c.counters.pair_collisions[p]) : 0.0;
                // The chi = 1 rate is linear in sqrt(T_i/m_i + T_j/m_j): its mean over the interval.
                const double root = std::sqrt(temp[i] / mix[i].mass + temp[j] / mix[j].mass);
                if (c.interval > 0.0) {
                    const double base = theory::pair_collision_rate(mix, i, j, 1.0, 1.0, 1.0) /
                                        std::sqrt(1.0 / mix[i].mass + 1.0 / mix[j].mass);
                    const double expected = base * 0.5 * (root + last_root_[p]) * volume * c.interval;
                    chi[p] = expected > 0.0 ? (counts[p] - last_pairs_[p]) / expected : 0.0;
                }
                last_root_[p] = root;
            }
        sink.vector("collisions_species_pairs", c.step, t, counts, "");
        sink.vector("contact_value_species_pairs", c.step, t, chi, "");
        last_pairs_ = counts;
        last_sqrt_temp_ = sqrt_temp;
        last_ = coll;
    }
    void save(CheckpointWriter& w) const override {
        w.put("observer.collisions.last", last_);
        w.put("observer.collisions.last_sqrt_temp", last_sqrt_temp_);
        w.put_vector("observer.collisions.last_pairs", last_pairs_);
        w.put_vector("observer.collisions.last_root", last_root_);
    }
    void load(const CheckpointReader& r) override {
        last_ = r.get<double>("observer.collisions.last");
        last_sqrt_temp_ = r.get<double>("observer.collisions.last_sqrt_temp");
        last_pairs_ = r.get_vector<double>("observer.collisions.last_pairs", table_.pairs());
        last_root_ = r.get_vector<double>("observer.collisions.last_root", table_.pairs());
    }

private:
    Units units_;
    SpeciesTable table_;
    double n_, last_ = 0.0, last_sqrt_temp_ = 0.0;
    std::vector<double> last_pairs_, last_root_;
};

/// Pressure p = (sum m |v|^2 + W/dt)/(3V) and Z = p/(n T), T the mixture's temperature.
class MixturePressure final : public Observer {
public:
    explicit MixturePressure(const Scene& s) : units_(s.units()), table_(species_table(s)) {}
    std::string_view name() const override { return "pressure"; }
    Needs needs() const override { return {.virial = true}; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        const SpeciesSums sums = species_sums(table_, c.velocity);
        const double n = static_cast<double>(c.velocity.size());
        write_pressure(c, sink, units_, sums.raw, sums.total, n);
    }

private:
    Units units_;
    SpeciesTable table_;
};

/// The total g(r) (`pair_distribution`, as for equal spheres) and each pair of species' partial
/// g_ab(r) (`pair_distribution_species`: rows in SpeciesTable::pair_index order, each over the same
/// r grid), at every observers.every-th sample. A reference sphere of species a counts its
/// neighbours of species b within the range; g_ab = counts / (references of a x n_b x shell), the
/// two orders of an unlike pair pooled. Above 20000 spheres every k-th is a reference, as for equal
/// spheres (distributions.cpp). The range is in reference diameters (observers.pair_range).
class MixturePairCorrelation final : public Observer {
public:
    static constexpr std::size_t kMaxReferences = 20000;
    explicit MixturePairCorrelation(const Scene& s)
        : units_(s.units()), table_(species_table(s)), every_(static_cast<std::size_t>(s.observers.every)),
          bins_(static_cast<std::size_t>(s.observers.pair_bins)),
          range_(std::min(s.observers.pair_range, 0.5 * s.derived.box_side / s.particles.diameter)) {}
    std::string_view name() const override { return "pair_correlation"; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        if (c.index % every_ != 0) return;
        const double width = range_ / static_cast<double>(bins_);
        write_pair_r_grid(sink, bins_, width, units_.length, r_written_);
        const std::size_t n = c.position.size(), k = table_.size();
        pos_.assign(c.position.begin(), c.position.end());
        std::vector<double> hist(k * k * bins_, 0.0); // ordered (a, b)
        std::vector<double> refs(k, 0.0);
        const double r2max = range_ * range_;
        const std::size_t stride = (n + kMaxReferences - 1) / kMaxReferences;
        CellList cells(c.box_side, n, range_);
        cells.insert_all(pos_);
        for (std::size_t i = 0; i < n; i += stride) {
            const auto a = static_cast<std::size_t>(table_.of[i]);
            refs[a] += 1.0;
            cells.for_neighbors(pos_[i], static_cast<int>(i), pos_, [&](int j, const Vec3& d) {
                const double r2 = norm2(d);
                if (r2 < r2max) {
                    const auto b = static_cast<std::size_t>(table_.of[static_cast<std::size_t>(j)]);
                    hist[(a * k + b) * bins_ + static_cast<std::size_t>(std::sqrt(r2) / width)] += 1.0;
                }
            });
        }
        const double volume = c.box_side * c.box_side * c.box_side;
        std::vector<double> total(bins_, 0.0), partial(table_.pairs() * bins_, 0.0);
        double all_refs = 0.0;
        for (double r : refs) all_refs += r;
        for (std::size_t bin = 0; bin < bins_; ++bin) {
            const double shell = pair_shell_volume(bin, width);
            double sum = 0.0;
            for (std::size_t a = 0; a < k; ++a)
                for (std::size_t b = 0; b < k; ++b) sum += hist[(a * k + b) * bins_ + bin];
            total[bin] = sum / (all_refs * static_cast<double>(n) / volume * shell);
            for (std::size_t a = 0; a < k; ++a)
                for (std::size_t b = a; b < k; ++b) {
                    const double na = static_cast<double>(table_.count[a]) / volume;
                    const double nb = static_cast<double>(table_.count[b]) / volume;
                    double counts = hist[(a * k + b) * bins_ + bin], ideal = refs[a] * nb * shell;
                    if (b != a) {
                        counts += hist[(b * k + a) * bins_ + bin];
                        ideal += refs[b] * na * shell;
                    }
                    partial[table_.pair_index(static_cast<int>(a), static_cast<int>(b)) * bins_ + bin] =
                        ideal > 0.0 ? counts / ideal : 0.0;
                }
        }
        const double t = c.time * units_.time();
        sink.vector("pair_distribution", c.step, t, total, "");
        sink.vector("pair_distribution_species", c.step, t, partial, "");
    }

private:
    Units units_;
    SpeciesTable table_;
    std::size_t every_, bins_;
    double range_;
    bool r_written_ = false;
    std::vector<Vec3> pos_;
};

/// Per species k, the densities of v_x / sqrt(T_k/m_k) (all three components) and of |v - U| /
/// sqrt(T_k/m_k), each sample scaled by the species' own temperature, block-averaged like the
/// equal-sphere histograms (`velocity_component_distribution_species`, `speed_distribution_species`:
/// one row per species, flattened; edges in velocity_component_edges, speed_edges), and at every
/// sample each species' Sonine a2 = (3/5)<c^4>/<c^2>^2 - 1 (`sonine_a2_species`).
class MixtureVelocityDistribution final : public Observer {
public:
    explicit MixtureVelocityDistribution(const Scene& s)
        : units_(s.units()), table_(species_table(s)), every_(static_cast<std::size_t>(s.observers.every)),
          bins_(static_cast<std::size_t>(s.observers.velocity_bins)) {}
    std::string_view name() const override { return "velocity_distribution"; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        const std::size_t k = table_.size();
        block_.write_edges(sink, bins_);
        // The centre-of-mass velocity, each species' <|v - U|^2> and <|v - U|^4>.
        Vec3 p{};
        double mass = 0.0;
        for (std::size_t i = 0; i < c.velocity.size(); ++i) {
            const double m = table_.mass[static_cast<std::size_t>(table_.of[i])];
            p += c.velocity[i] * m;
            mass += m;
        }
        const Vec3 u = p * (1.0 / mass);
        std::vector<double> s2(k, 0.0), s4(k, 0.0);
        for (std::size_t i = 0; i < c.velocity.size(); ++i) {
            const auto a = static_cast<std::size_t>(table_.of[i]);
            const double w2 = norm2(c.velocity[i] - u);
            s2[a] += w2;
            s4[a] += w2 * w2;
        }
        std::vector<double> scale(k), a2(k);
        for (std::size_t a = 0; a < k; ++a) {
            const double n = static_cast<double>(table_.count[a]);
            scale[a] = std::sqrt(s2[a] / (3.0 * n)); // sqrt(T_k/m_k)
            a2[a] = s2[a] > 0.0 ? 0.6 * (s4[a] / n) / ((s2[a] / n) * (s2[a] / n)) - 1.0 : 0.0;
        }
        const double t = c.time * units_.time();
        sink.vector("sonine_a2_species", c.step, t, a2, "");
        const double wc = 2.0 * kRange / static_cast<double>(bins_), ws = kRange / static_cast<double>(bins_);
        block_.comp.resize(k * bins_, 0.0);
        block_.speed.resize(k * bins_, 0.0);
        for (std::size_t i = 0; i < c.velocity.size(); ++i) {
            const auto a = static_cast<std::size_t>(table_.of[i]);
            if (!(scale[a] > 0.0)) continue;
            const Vec3 w = c.velocity[i] - u;
            const double n = static_cast<double>(table_.count[a]);
            for (int d = 0; d < 3; ++d) {
                const double x = w[d] / scale[a];
                if (x >= -kRange && x < kRange)
                    block_.comp[a * bins_ + static_cast<std::size_t>((x + kRange) / wc)] += 1.0 / (3.0 * n * wc);
            }
            const double sp = norm(w) / scale[a];
            if (sp < kRange) block_.speed[a * bins_ + static_cast<std::size_t>(sp / ws)] += 1.0 / (n * ws);
        }
        ++block_.count;
        if (c.index % every_ != 0) return;
        block_.write(c, sink, t, "velocity_component_distribution_species", "speed_distribution_species");
    }
    void save(CheckpointWriter& w) const override { block_.save(w, "observer.vdist_species"); }
    void load(const CheckpointReader& r) override {
        block_.load(r, "observer.vdist_species", table_.size() * bins_,
                    "per-species velocity-distribution accumulators do not have species x observers.velocity_bins bins");
    }

private:
    static constexpr double kRange = VelocityBlock::kRange; // in units of sqrt(T_k/m_k), as for equal spheres
    Units units_;
    SpeciesTable table_;
    std::size_t every_, bins_;
    VelocityBlock block_;
};

} // namespace

std::unique_ptr<Observer> make_mixture_velocity_distribution(const Scene& s) {
    return std::make_unique<MixtureVelocityDistribution>(s);
}
std::unique_ptr<Observer> make_mixture_pair_correlation(const Scene& s) {
    return std::make_unique<MixturePairCorrelation>(s);
}
std::unique_ptr<Observer> make_mixture_energy(const Scene& s) { return std::make_unique<MixtureEnergy>(s); }
std::unique_ptr<Observer> make_mixture_collisions(const Scene& s) { return std::make_unique<MixtureCollisions>(s); }
std::unique_ptr<Observer> make_mixture_pressure(const Scene& s) { return std::make_unique<MixturePressure>(s); }

} // namespace gg::observers
