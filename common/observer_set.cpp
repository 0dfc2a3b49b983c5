#include "observer.hpp"

#include <iterator>
#include <string>

#include "observers/observers.hpp"
#include "species.hpp"

namespace gg {

namespace {
// The one name -> factory table of this extension point. Energy and collisions are always on
// (they feed the summary fits and cost O(N) per sample); the rest follow [observers].
struct Entry {
    std::string_view name;
    bool (*enabled)(const Scene&);
    std::unique_ptr<Observer> (*make)(const Scene&);
};
constexpr Entry kObservers[] = {
    {"energy", [](const Scene&) { return true; }, observers::make_energy},
    {"collisions", [](const Scene&) { return true; }, observers::make_collisions},
    {"pressure", [](const Scene& s) { return s.observers.pressure; }, observers::make_pressure},
    {"velocity_distribution", [](const Scene& s) { return s.observers.velocity_distribution; },
     observers::make_velocity_distribution},
    {"pair_correlation", [](const Scene& s) { return s.observers.pair_correlation; },
     observers::make_pair_correlation},
    {"structure", [](const Scene& s) { return s.observers.structure; }, observers::make_structure},
    {"correlations", [](const Scene& s) { return s.observers.correlations; }, observers::make_correlations},
    {"velocity_tails", [](const Scene& s) { return s.observers.velocity_tails; }, observers::make_velocity_tails},
    {"shear", [](const Scene& s) { return s.is_sheared(); }, observers::make_shear},
};
} // namespace

// Forwards to the run's sink and keeps the steady-state series (driven scenes).
class RecordingSink final : public ObservableSink {
public:
    RecordingSink(ObservableSink& out, std::vector<std::vector<double>>& keep, std::vector<char>& seen,
                  const std::vector<char>& wanted)
        : out_(out), keep_(keep), seen_(seen), wanted_(wanted) {}
    void scalar(std::string_view name, std::int64_t step, double time, double value, std::string_view unit) override {
        for (std::size_t k = 0; k < std::size(ObserverSet::kSteadySeries); ++k)
            if (wanted_[k] && name == ObserverSet::kSteadySeries[k]) {
                keep_[k].push_back(value);
                seen_[k] = 1;
            }
        out_.scalar(name, step, time, value, unit);
    }
    void vector(std::string_view name, std::int64_t step, double time, std::span<const double> value,
                std::string_view unit) override {
        out_.vector(name, step, time, value, unit);
    }
    void fixed(std::string_view name, std::span<const double> value, std::string_view unit) override {
        out_.fixed(name, value, unit);
    }
    void flush() override { out_.flush(); }

private:
    ObservableSink& out_;
    std::vector<std::vector<double>>& keep_;
    std::vector<char>& seen_;
    const std::vector<char>& wanted_;
};

ObserverSet::ObserverSet(const Scene& scene)
    : units_(scene.units()), n_(static_cast<double>(scene.particles.count)), driven_(scene.is_driven()),
      shear_rate_(scene.shear.rate * scene.units().time()) {
    // Driven and sheared scenes keep their steady-state series, mixtures their temperature ratio, and
    // every scene the transverse mode (the summary's check of homogeneity).
    const bool steady = driven_ || scene.is_sheared() || scene.is_mixture();
    steady_.resize(std::size(kSteadySeries));
    steady_wanted_.assign(steady_.size(), steady ? 1 : 0);
    steady_wanted_.back() = 1; // transverse_velocity_mode
    if (scene.is_mixture()) {
        const SpeciesTable t = species_table(scene);
        mass_.resize(t.of.size());
        for (std::size_t i = 0; i < mass_.size(); ++i) mass_[i] = t.mass[static_cast<std::size_t>(t.of[i])];
        inertia_.resize(t.of.size());
        for (std::size_t i = 0; i < inertia_.size(); ++i) inertia_[i] = t.inertia(static_cast<std::size_t>(t.of[i]));
    }
    steady_seen_.assign(steady_.size(), 0);
    for (const auto& e : kObservers) {
        if (!e.enabled(scene)) continue;
        observers_.push_back(e.make(scene));
        needs_ |= observers_.back()->needs();
    }
}

void ObserverSet::tally(const SampleContext& in) {
    const SampleContext ctx = shear_rate_ > 0.0 ? peculiar(in) : in;
    for (auto& o : observers_)
        if (o->tallies()) o->tally(ctx);
}

// Sheared runs (theory.md 12.3): every observer sees the peculiar velocity c = v - u(y) - U, u(y) =
// gamma (y - L/2) x the imposed flow and U the mean of v - u(y) (the Lees-Edwards wraps move the
// centre of mass by +-J, so the profile's zero drifts); the box-frame velocity stays at hand.
SampleContext ObserverSet::peculiar(const SampleContext& in) {
    const double half = 0.5 * in.box_side;
    const std::size_t n = in.velocity.size();
    peculiar_.resize(n);
    Vec3 mean{};
    for (std::size_t i = 0; i < n; ++i) {
        Vec3 c = in.velocity[i];
        c.x -= shear_rate_ * (in.position[i].y - half);
        peculiar_[i] = c;
        mean += c;
    }
    mean *= 1.0 / static_cast<double>(n);
    for (auto& c : peculiar_) c -= mean;
    SampleContext out = in;
    out.velocity = peculiar_;
    out.lab_velocity = in.velocity;
    return out;
}

const std::vector<double>* ObserverSet::steady_series(std::string_view name) const {
    for (std::size_t k = 0; k < steady_.size(); ++k)
        if (name == kSteadySeries[k] && steady_seen_[k]) return &steady_[k];
    return nullptr;
}

void ObserverSet::sample(const SampleContext& in, ObservableSink& sink) {
    const SampleContext ctx = shear_rate_ > 0.0 ? peculiar(in) : in;
    RecordingSink rec(sink, steady_, steady_seen_, steady_wanted_);
    for (auto& o : observers_) o->sample(ctx, rec);
    double tr = 0.0, rot = 0.0;
    if (mass_.empty()) {
        for (const auto& v : ctx.velocity) tr += norm2(v);
    } else {
        for (std::size_t i = 0; i < ctx.velocity.size(); ++i) tr += mass_[i] * norm2(ctx.velocity[i]);
    }
    if (inertia_.empty()) {
        for (const auto& w : ctx.angular_velocity) rot += norm2(w);
        rot *= 0.05; // I/2 with I = 1/10 in reduced units
    } else {
        for (std::size_t i = 0; i < ctx.angular_velocity.size(); ++i) rot += inertia_[i] * norm2(ctx.angular_velocity[i]);
        rot *= 0.5;
    }
    times_.push_back(ctx.time * units_.time());
    e_tr_.push_back(0.5 * tr * units_.energy());
    e_rot_.push_back(rot * units_.energy());
    coll_.push_back(2.0 * static_cast<double>(ctx.counters.collisions) / n_);
    sink.flush();
}

} // namespace gg

namespace gg {

void ObserverSet::save(CheckpointWriter& w) const {
    w.put_vector("observers.times", times_);
    w.put_vector("observers.e_tr", e_tr_);
    w.put_vector("observers.e_rot", e_rot_);
    w.put_vector("observers.collisions", coll_);
    for (std::size_t k = 0; k < steady_.size(); ++k)
        if (steady_seen_[k]) w.put_vector("observers.steady." + std::string(kSteadySeries[k]), steady_[k]);
    for (const auto& o : observers_) o->save(w);
}

void ObserverSet::load(const CheckpointReader& r) {
    times_ = r.get_vector<double>("observers.times");
    e_tr_ = r.get_vector<double>("observers.e_tr");
    e_rot_ = r.get_vector<double>("observers.e_rot");
    coll_ = r.get_vector<double>("observers.collisions");
    r.require(e_tr_.size() == times_.size() && e_rot_.size() == times_.size() && coll_.size() == times_.size(),
              "the observers' energy and time series have different lengths");
    for (std::size_t k = 0; k < steady_.size(); ++k) {
        const std::string key = "observers.steady." + std::string(kSteadySeries[k]);
        if (!r.has(key)) continue; // its observer is off
        steady_[k] = r.get_vector<double>(key);
        steady_seen_[k] = 1;
        r.require(steady_[k].size() == times_.size(), "the observers' steady-state series have the wrong length");
    }
    for (auto& o : observers_) o->load(r);
}

} // namespace gg
