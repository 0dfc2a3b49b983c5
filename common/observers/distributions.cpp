#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "cell_list.hpp"
#include "observers/observers.hpp"
#include "observers/velocity_block.hpp"

namespace gg::observers {

void write_pair_r_grid(ObservableSink& sink, std::size_t bins, double width, double length_unit, bool& written) {
    if (written) return;
    std::vector<double> r(bins);
    for (std::size_t b = 0; b < bins; ++b) r[b] = (static_cast<double>(b) + 0.5) * width * length_unit;
    sink.fixed("pair_distribution_r", r, "m");
    written = true;
}

double pair_shell_volume(std::size_t bin, double width) {
    const double r0 = static_cast<double>(bin) * width, r1 = r0 + width;
    return 4.0 / 3.0 * std::numbers::pi * (r1 * r1 * r1 - r0 * r0 * r0);
}

void write_pressure(const SampleContext& c, ObservableSink& sink, const Units& units, double sum_mv2, double sum_mu2,
                    double n) {
    const double volume = c.box_side * c.box_side * c.box_side;
    const double virial_rate = c.interval > 0.0 ? c.counters.virial / c.interval : 0.0;
    const double p = (sum_mv2 + virial_rate) / (3.0 * volume);
    const double temp = sum_mu2 / (3.0 * n);
    const double t = c.time * units.time();
    sink.scalar("pressure", c.step, t, p * units.pressure(), "Pa");
    sink.scalar("compressibility", c.step, t, temp > 0.0 ? p * volume / (n * temp) : 0.0, "");
}

namespace {

class Pressure final : public Observer {
public:
    explicit Pressure(const Scene& s) : units_(s.units()), n_(static_cast<double>(s.particles.count)) {}
    std::string_view name() const override { return "pressure"; }
    Needs needs() const override { return {.virial = true}; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        double sum2 = 0.0;
        for (const auto& v : c.velocity) sum2 += norm2(v);
        write_pressure(c, sink, units_, sum2, sum2, n_);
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
        block_.write_edges(sink, bins_);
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
        // Block average, like the paper's Figs. 1-3 (velocity_block.hpp).
        block_.comp.resize(bins_, 0.0);
        block_.speed.resize(bins_, 0.0);
        for (std::size_t b = 0; b < bins_; ++b) {
            block_.comp[b] += comp[b] / (3.0 * n * wc);
            block_.speed[b] += speed[b] / (n * ws);
        }
        ++block_.count;
        if (c.index % every_ != 0) return;
        block_.write(c, sink, c.time * units_.time(), "velocity_component_distribution", "speed_distribution");
    }
    void save(CheckpointWriter& w) const override { block_.save(w, "observer.vdist"); }
    void load(const CheckpointReader& r) override {
        block_.load(r, "observer.vdist", bins_, "velocity-distribution accumulators do not have observers.velocity_bins bins");
    }

private:
    static constexpr double kRange = VelocityBlock::kRange; // in units of sqrt(T/m)
    Units units_;
    std::size_t every_, bins_;
    VelocityBlock block_;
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
        write_pair_r_grid(sink, bins_, width, units_.length, r_written_);
        const std::size_t n = c.position.size();
        pos_.assign(c.position.begin(), c.position.end());
        std::vector<double> hist(bins_, 0.0);
        const double r2max = range_ * range_;
        // Up to kMaxReferences spheres (every stride-th) count their neighbours: g(r) of a huge
        // state costs as much as that of 2e4 spheres (at N = 1e5 it took 90 % of a short run's
        // wall time). Below that every sphere is a reference, and each pair is counted from both
        // ends, as the full double loop did (the same counts, the same bits).
        const std::size_t stride = (n + kMaxReferences - 1) / kMaxReferences;
        std::size_t refs = 0;
        if (stride == 1) {
            all_pairs(c.box_side, r2max, width, hist);
            refs = n;
        } else {
            CellList cells(c.box_side, n, range_);
            cells.insert_all(pos_);
            for (std::size_t i = 0; i < n; i += stride, ++refs)
                cells.for_neighbors(pos_[i], static_cast<int>(i), pos_, [&](int, const Vec3& d) {
                    const double r2 = norm2(d);
                    if (r2 < r2max) hist[static_cast<std::size_t>(std::sqrt(r2) / width)] += 1.0;
                });
        }
        const double density = static_cast<double>(n) / (c.box_side * c.box_side * c.box_side);
        for (std::size_t b = 0; b < bins_; ++b) hist[b] /= static_cast<double>(refs) * density * pair_shell_volume(b, width);
        sink.vector("pair_distribution", c.step, c.time * units_.time(), hist, "");
    }

private:
    // Every pair once, counted twice: the integer counts (so the bits) of every sphere counting its
    // neighbours, since the minimum image of r_i - r_j is exactly minus that of r_j - r_i. Cells
    // of range/k (k = 3, 2 or 1, the largest with 2k + 1 distinct cells per side) and the half of
    // their (2k + 1)^3 neighbourhood that can hold a pair within range: at N = 1000, phi = 0.1 a
    // sixth of the distances of the 3-cell scan (half of all pairs), which took half of the
    // default scene's edmd run.
    void all_pairs(double side, double r2max, double bin_width, std::vector<double>& hist) {
        const std::size_t n = pos_.size();
        const PeriodicBox box{side};
        int k = 3, m = 0;
        for (; k >= 1; --k) {
            m = static_cast<int>(std::floor(side * k / range_));
            if (m >= 2 * k + 1) break;
        }
        auto count = [&](const Vec3& a, const Vec3& b) {
            const double r2 = norm2(box.minimum_image(b - a));
            if (r2 < r2max) hist[static_cast<std::size_t>(std::sqrt(r2) / bin_width)] += 2.0;
        };
        if (k < 1) { // under three ranges across: one cell
            for (std::size_t i = 0; i < n; ++i)
                for (std::size_t j = i + 1; j < n; ++j) count(pos_[i], pos_[j]);
            return;
        }
        const double w = side / m;
        auto cell_of = [&](double x) { return std::clamp(static_cast<int>(x / w), 0, m - 1); };
        const std::size_t cells = static_cast<std::size_t>(m) * m * m;
        start_.assign(cells + 1, 0);
        cell_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            cell_[i] = (cell_of(pos_[i].z) * m + cell_of(pos_[i].y)) * m + cell_of(pos_[i].x);
            ++start_[static_cast<std::size_t>(cell_[i]) + 1];
        }
        for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
        sorted_.resize(n);
        fill_ = start_;
        for (std::size_t i = 0; i < n; ++i) sorted_[fill_[static_cast<std::size_t>(cell_[i])]++] = pos_[i];
        // Offsets after (0, 0, 0) in lexicographic order whose cells can hold a pair within range.
        std::vector<std::array<int, 3>> offsets;
        for (int dz = 0; dz <= k; ++dz)
            for (int dy = dz == 0 ? 0 : -k; dy <= k; ++dy)
                for (int dx = (dz == 0 && dy == 0) ? 1 : -k; dx <= k; ++dx) {
                    auto gap = [](int d) { return std::max(std::abs(d) - 1, 0); };
                    const double g2 = (gap(dx) * gap(dx) + gap(dy) * gap(dy) + gap(dz) * gap(dz)) * w * w;
                    if (g2 < r2max) offsets.push_back({dx, dy, dz});
                }
        for (int cz = 0; cz < m; ++cz)
            for (int cy = 0; cy < m; ++cy)
                for (int cx = 0; cx < m; ++cx) {
                    const auto c = static_cast<std::size_t>((cz * m + cy) * m + cx);
                    for (std::size_t a = start_[c]; a < start_[c + 1]; ++a)
                        for (std::size_t b = a + 1; b < start_[c + 1]; ++b) count(sorted_[a], sorted_[b]);
                    for (const auto& o : offsets) {
                        const auto d = static_cast<std::size_t>(
                            (((cz + o[2] + m) % m) * m + (cy + o[1] + m) % m) * m + (cx + o[0] + m) % m);
                        for (std::size_t a = start_[c]; a < start_[c + 1]; ++a)
                            for (std::size_t b = start_[d]; b < start_[d + 1]; ++b) count(sorted_[a], sorted_[b]);
                    }
                }
    }

    Units units_;
    std::size_t every_, bins_;
    double range_;
    bool r_written_ = false;
    std::vector<Vec3> pos_, sorted_;
    std::vector<int> cell_;
    std::vector<std::size_t> start_, fill_;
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

std::unique_ptr<Observer> make_pressure(const Scene& s) {
    if (s.is_mixture()) return make_mixture_pressure(s); // mixture.cpp
    return std::make_unique<Pressure>(s);
}
std::unique_ptr<Observer> make_velocity_distribution(const Scene& s) {
    if (s.is_mixture()) return make_mixture_velocity_distribution(s); // mixture.cpp
    return std::make_unique<VelocityDistribution>(s);
}
std::unique_ptr<Observer> make_pair_correlation(const Scene& s) {
    if (s.is_sheared()) return make_sheared_pair_correlation(s); // shear.cpp
    if (s.is_mixture()) return make_mixture_pair_correlation(s); // mixture.cpp
    return std::make_unique<PairCorrelation>(s);
}
std::unique_ptr<Observer> make_structure(const Scene& s) { return std::make_unique<Structure>(s); }
std::unique_ptr<Observer> make_velocity_tails(const Scene& s) { return std::make_unique<VelocityTails>(s); }

} // namespace gg::observers
