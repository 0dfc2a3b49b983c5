#include <cmath>
#include <numbers>
#include <vector>

#include "cell_list.hpp"
#include "observers/observers.hpp"

namespace gg::observers {
namespace {

class Pressure final : public Observer {
public:
    explicit Pressure(const Scene& s) : units_(s.units()), n_(static_cast<double>(s.particles.count)) {}
    std::string_view name() const override { return "pressure"; }
    Needs needs() const override { return {.virial = true}; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        double sum2 = 0.0;
        for (const auto& v : c.velocity) sum2 += norm2(v);
        const double volume = c.box_side * c.box_side * c.box_side;
        const double virial_rate = c.interval > 0.0 ? c.counters.virial / c.interval : 0.0;
        const double p = (sum2 + virial_rate) / (3.0 * volume);
        const double temp = sum2 / (3.0 * n_);
        const double t = c.time * units_.time();
        sink.scalar("pressure", c.step, t, p * units_.pressure(), "Pa");
        sink.scalar("compressibility", c.step, t, temp > 0.0 ? p * volume / (n_ * temp) : 0.0, "");
    }

private:
    Units units_;
    double n_;
};

class VelocityDistribution final : public Observer {
public:
    explicit VelocityDistribution(const Scene& s)
        : units_(s.units()), every_(static_cast<std::size_t>(s.observers.every)),
          bins_(static_cast<std::size_t>(s.observers.velocity_bins)) {}
    std::string_view name() const override { return "velocity_distribution"; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        if (!edges_written_) {
            std::vector<double> ce(bins_ + 1), se(bins_ + 1);
            for (std::size_t b = 0; b <= bins_; ++b) {
                ce[b] = -kRange + 2.0 * kRange * static_cast<double>(b) / static_cast<double>(bins_);
                se[b] = kRange * static_cast<double>(b) / static_cast<double>(bins_);
            }
            sink.fixed("velocity_component_edges", ce, "");
            sink.fixed("speed_edges", se, "");
            edges_written_ = true;
        }
        const double n = static_cast<double>(c.velocity.size());
        double sum2 = 0.0;
        for (const auto& v : c.velocity) sum2 += norm2(v);
        const double scale = std::sqrt(sum2 / (3.0 * n)); // sqrt(T/m)
        std::vector<double> comp(bins_, 0.0), speed(bins_, 0.0);
        const double wc = 2.0 * kRange / static_cast<double>(bins_), ws = kRange / static_cast<double>(bins_);
        if (scale > 0.0) {
            for (const auto& v : c.velocity) {
                for (int k = 0; k < 3; ++k) {
                    const double x = v[k] / scale;
                    if (x >= -kRange && x < kRange) comp[static_cast<std::size_t>((x + kRange) / wc)] += 1.0;
                }
                const double sp = norm(v) / scale;
                if (sp < kRange) speed[static_cast<std::size_t>(sp / ws)] += 1.0;
            }
        }
        // Block average, like the paper's Figs. 1-3: every sample adds to the block, and every
        // observers.every-th sample writes the block's mean and starts a new one.
        acc_comp_.resize(bins_, 0.0);
        acc_speed_.resize(bins_, 0.0);
        for (std::size_t b = 0; b < bins_; ++b) {
            acc_comp_[b] += comp[b] / (3.0 * n * wc);
            acc_speed_[b] += speed[b] / (n * ws);
        }
        ++in_block_;
        if (c.index % every_ != 0) return;
        for (std::size_t b = 0; b < bins_; ++b) {
            comp[b] = acc_comp_[b] / in_block_;
            speed[b] = acc_speed_[b] / in_block_;
        }
        const double t = c.time * units_.time();
        sink.vector("velocity_component_distribution", c.step, t, comp, "");
        sink.vector("speed_distribution", c.step, t, speed, "");
        sink.scalar("velocity_distribution_block", c.step, t, static_cast<double>(in_block_), "");
        std::fill(acc_comp_.begin(), acc_comp_.end(), 0.0);
        std::fill(acc_speed_.begin(), acc_speed_.end(), 0.0);
        in_block_ = 0;
    }
    void save(CheckpointWriter& w) const override {
        w.put_vector("observer.vdist.comp", acc_comp_);
        w.put_vector("observer.vdist.speed", acc_speed_);
        w.put("observer.vdist.count", in_block_);
    }
    void load(const CheckpointReader& r) override {
        acc_comp_ = r.get_vector<double>("observer.vdist.comp");
        acc_speed_ = r.get_vector<double>("observer.vdist.speed");
        r.require((acc_comp_.empty() || acc_comp_.size() == bins_) && acc_speed_.size() == acc_comp_.size(),
                  "velocity-distribution accumulators do not have observers.velocity_bins bins");
        in_block_ = r.get<std::uint64_t>("observer.vdist.count");
    }

private:
    static constexpr double kRange = 6.0; // in units of sqrt(T/m)
    Units units_;
    std::size_t every_, bins_;
    bool edges_written_ = false;
    std::vector<double> acc_comp_, acc_speed_;
    std::uint64_t in_block_ = 0;
};

class PairCorrelation final : public Observer {
public:
    static constexpr std::size_t kMaxReferences = 20000;
    explicit PairCorrelation(const Scene& s)
        : units_(s.units()), every_(static_cast<std::size_t>(s.observers.every)),
          bins_(static_cast<std::size_t>(s.observers.pair_bins)),
          range_(std::min(s.observers.pair_range, 0.5 * s.derived.box_side / s.particles.diameter)) {}
    std::string_view name() const override { return "pair_correlation"; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        if (c.index % every_ != 0) return;
        const double width = range_ / static_cast<double>(bins_);
        if (!r_written_) {
            std::vector<double> r(bins_);
            for (std::size_t b = 0; b < bins_; ++b) r[b] = (static_cast<double>(b) + 0.5) * width * units_.length;
            sink.fixed("pair_distribution_r", r, "m");
            r_written_ = true;
        }
        const std::size_t n = c.position.size();
        pos_.assign(c.position.begin(), c.position.end());
        CellList cells(c.box_side, n, range_);
        cells.insert_all(pos_);
        std::vector<double> hist(bins_, 0.0);
        const double r2max = range_ * range_;
        // Up to kMaxReferences spheres (every stride-th) count their neighbours: g(r) of a huge
        // state costs as much as that of 2e4 spheres (at N = 1e5 it took 90 % of a short run's
        // wall time). Below that every sphere is a reference, and each pair is counted from both
        // ends, as the full double loop did (the same counts, the same bits).
        const std::size_t stride = (n + kMaxReferences - 1) / kMaxReferences;
        std::size_t refs = 0;
        for (std::size_t i = 0; i < n; i += stride, ++refs)
            cells.for_neighbors(pos_[i], static_cast<int>(i), pos_, [&](int, const Vec3& d) {
                const double r2 = norm2(d);
                if (r2 < r2max) hist[static_cast<std::size_t>(std::sqrt(r2) / width)] += 1.0;
            });
        const double density = static_cast<double>(n) / (c.box_side * c.box_side * c.box_side);
        for (std::size_t b = 0; b < bins_; ++b) {
            const double r0 = static_cast<double>(b) * width, r1 = r0 + width;
            const double shell = 4.0 / 3.0 * std::numbers::pi * (r1 * r1 * r1 - r0 * r0 * r0);
            hist[b] /= static_cast<double>(refs) * density * shell;
        }
        sink.vector("pair_distribution", c.step, c.time * units_.time(), hist, "");
    }

private:
    Units units_;
    std::size_t every_, bins_;
    double range_;
    bool r_written_ = false;
    std::vector<Vec3> pos_;
};

class Structure final : public Observer {
public:
    explicit Structure(const Scene& s) : units_(s.units()) {}
    std::string_view name() const override { return "structure"; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        const std::size_t n = c.position.size();
        const double L = c.box_side, k = 2.0 * std::numbers::pi / L;
        // Density fluctuations over cells of about two diameters.
        const int m = std::max(1, static_cast<int>(L / 2.0));
        std::vector<double> counts(static_cast<std::size_t>(m) * m * m, 0.0);
        auto cell = [&](double x) { return std::min(m - 1, static_cast<int>(x / L * m)); };
        for (const auto& r : c.position) counts[(cell(r.z) * m + cell(r.y)) * m + cell(r.x)] += 1.0;
        const double mean = static_cast<double>(n) / static_cast<double>(counts.size());
        double var = 0.0;
        for (double x : counts) var += (x - mean) * (x - mean);
        var /= static_cast<double>(counts.size());
        // Fourier sums at k_min along each axis.
        double s_k = 0.0, trans = 0.0, longi = 0.0, temp = 0.0;
        for (const auto& v : c.velocity) temp += norm2(v);
        temp /= 3.0 * static_cast<double>(n);
        for (int a = 0; a < 3; ++a) {
            double rho_re = 0, rho_im = 0, j_re[3] = {0, 0, 0}, j_im[3] = {0, 0, 0};
            for (std::size_t i = 0; i < n; ++i) {
                const double ph = k * c.position[i][a], cs = std::cos(ph), sn = std::sin(ph);
                rho_re += cs;
                rho_im += sn;
                for (int b = 0; b < 3; ++b) {
                    j_re[b] += c.velocity[i][b] * cs;
                    j_im[b] += c.velocity[i][b] * sn;
                }
            }
            s_k += (rho_re * rho_re + rho_im * rho_im) / static_cast<double>(n);
            for (int b = 0; b < 3; ++b) {
                const double amp = (j_re[b] * j_re[b] + j_im[b] * j_im[b]) /
                                   (static_cast<double>(n) * std::max(temp, 1e-300));
                (b == a ? longi : trans) += amp;
            }
        }
        const double t = c.time * units_.time();
        sink.scalar("density_fluctuation", c.step, t, mean > 0 ? var / mean : 0.0, "");
        sink.scalar("structure_factor_kmin", c.step, t, s_k / 3.0, "");
        sink.scalar("transverse_velocity_mode", c.step, t, trans / 6.0, "");
        sink.scalar("longitudinal_velocity_mode", c.step, t, longi / 3.0, "");
    }

private:
    Units units_;
};

// The tails need ~1e9 speeds, so this histogram is accumulated over the whole run (and over the
// tallies between samples) instead of being averaged in blocks like velocity_distribution.
class VelocityTails final : public Observer {
public:
    explicit VelocityTails(const Scene& s)
        : units_(s.units()), every_(static_cast<std::size_t>(s.observers.every)),
          bins_(static_cast<std::size_t>(s.observers.tail_bins)), range_(s.observers.tail_range),
          from_(s.units().to_reduced_time(s.observers.tails_from)), counts_(bins_, 0.0) {}
    std::string_view name() const override { return "velocity_tails"; }
    bool tallies() const override { return true; }
    void tally(const SampleContext& c) override {
        if (c.time < from_ || c.velocity.empty()) return;
        const double n = static_cast<double>(c.velocity.size());
        Vec3 u{};
        for (const auto& v : c.velocity) u += v;
        u *= 1.0 / n;
        double sum2 = 0.0;
        for (const auto& v : c.velocity) sum2 += norm2(v - u);
        if (!(sum2 > 0.0)) return;
        const double inv_vt = 1.0 / std::sqrt(2.0 * sum2 / (3.0 * n)); // 1/sqrt(2T/m)
        const double per_bin = static_cast<double>(bins_) / range_;
        for (const auto& v : c.velocity) {
            const double b = norm(v - u) * inv_vt * per_bin;
            if (b < static_cast<double>(bins_)) counts_[static_cast<std::size_t>(b)] += 1.0;
        }
        speeds_ += c.velocity.size();
        ++tallies_;
    }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        tally(c);
        if (!edges_written_) {
            std::vector<double> edges(bins_ + 1);
            for (std::size_t b = 0; b <= bins_; ++b) edges[b] = range_ * static_cast<double>(b) / static_cast<double>(bins_);
            sink.fixed("tail_edges", edges, "");
            edges_written_ = true;
        }
        if (c.index % every_ != 0 && !c.final_sample) return;
        std::vector<double> f(bins_, 0.0);
        const double w = range_ / static_cast<double>(bins_);
        if (speeds_ > 0)
            for (std::size_t b = 0; b < bins_; ++b) {
                const double lo = w * static_cast<double>(b), hi = lo + w;
                const double shell = 4.0 * std::numbers::pi / 3.0 * (hi * hi * hi - lo * lo * lo);
                f[b] = counts_[b] / (static_cast<double>(speeds_) * shell);
            }
        const double t = c.time * units_.time();
        sink.vector("tail_counts", c.step, t, counts_, "");
        sink.vector("tail_distribution", c.step, t, f, "");
        sink.scalar("tail_tallies", c.step, t, static_cast<double>(tallies_), "");
    }
    void save(CheckpointWriter& w) const override {
        w.put_vector("observer.tails.counts", counts_);
        w.put("observer.tails.speeds", speeds_);
        w.put("observer.tails.tallies", tallies_);
    }
    void load(const CheckpointReader& r) override {
        counts_ = r.get_vector<double>("observer.tails.counts");
        r.require(counts_.size() == bins_, "the tails histogram does not have observers.tail_bins bins");
        speeds_ = r.get<std::uint64_t>("observer.tails.speeds");
        tallies_ = r.get<std::uint64_t>("observer.tails.tallies");
    }

private:
    Units units_;
    std::size_t every_, bins_;
    double range_, from_;
    std::vector<double> counts_;
    std::uint64_t speeds_ = 0, tallies_ = 0;
    bool edges_written_ = false;
};

} // namespace

std::unique_ptr<Observer> make_pressure(const Scene& s) { return std::make_unique<Pressure>(s); }
std::unique_ptr<Observer> make_velocity_distribution(const Scene& s) {
    return std::make_unique<VelocityDistribution>(s);
}
std::unique_ptr<Observer> make_pair_correlation(const Scene& s) {
    return std::make_unique<PairCorrelation>(s);
}
std::unique_ptr<Observer> make_structure(const Scene& s) { return std::make_unique<Structure>(s); }
std::unique_ptr<Observer> make_velocity_tails(const Scene& s) { return std::make_unique<VelocityTails>(s); }

} // namespace gg::observers
