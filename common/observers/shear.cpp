// Observers of uniform shear flow (docs/theory.md 12.3): the pressure tensor, the shear viscosity,
// the normal-stress differences and the velocity profile; and g(r) with the sheared minimum image.
#include "observers/observers.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include "lees_edwards.hpp"

namespace gg::observers {
namespace {

class Shear final : public Observer {
public:
    explicit Shear(const Scene& s)
        : units_(s.units()), rate_(s.shear.rate * s.units().time()), n_(static_cast<double>(s.particles.count)),
          bins_(static_cast<std::size_t>(s.shear.profile_bins)) {}
    std::string_view name() const override { return "shear"; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        const double L = c.box_side, volume = L * L * L;
        const double t = c.time * units_.time();
        if (!written_) {
            std::vector<double> y(bins_);
            for (std::size_t b = 0; b < bins_; ++b) y[b] = (static_cast<double>(b) + 0.5) * L / static_cast<double>(bins_) * units_.length;
            sink.fixed("velocity_profile_y", y, "m");
            written_ = true;
        }
        // Kinetic part: the peculiar velocities (ObserverSet subtracted the flow and its drift).
        std::array<double, 9> kin{};
        double sum2 = 0.0;
        for (const auto& v : c.velocity) {
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) kin[3 * a + b] += v[a] * v[b];
            sum2 += norm2(v);
        }
        std::array<double, 9> p{};
        const bool have_interval = c.interval > 0.0;
        for (int k = 0; k < 9; ++k) {
            kin[k] /= volume;
            const double coll = have_interval ? c.counters.stress[k] / (volume * c.interval) : std::nan("");
            p[k] = kin[k] + coll;
        }
        const double pu = units_.pressure();
        auto sym6 = [&](const std::array<double, 9>& m) {
            return std::vector<double>{m[0] * pu, m[4] * pu, m[8] * pu, 0.5 * (m[1] + m[3]) * pu,
                                       0.5 * (m[2] + m[6]) * pu, 0.5 * (m[5] + m[7]) * pu};
        };
        sink.vector("pressure_tensor", c.step, t, sym6(p), "Pa");
        sink.vector("pressure_tensor_kinetic", c.step, t, sym6(kin), "Pa");
        const double pxy = 0.5 * (p[1] + p[3]);
        const double eta_unit = units_.pressure() * units_.time();
        sink.scalar("shear_stress", c.step, t, -pxy * pu, "Pa");
        sink.scalar("shear_viscosity", c.step, t, -pxy / rate_ * eta_unit, "Pa s");
        sink.scalar("normal_stress_difference_1", c.step, t, (p[0] - p[4]) * pu, "Pa");
        sink.scalar("normal_stress_difference_2", c.step, t, (p[4] - p[8]) * pu, "Pa");
        // Shear-rate scaled (theory.md 12): T* = T/(m sigma^2 gamma^2), eta sigma/(m gamma).
        const double temp = sum2 / (3.0 * n_);
        sink.scalar("temperature_scaled", c.step, t, temp / (rate_ * rate_), "");
        sink.scalar("viscosity_scaled", c.step, t, -pxy / (rate_ * rate_), "");
        // The velocity profile: mean peculiar v_x per layer of y, and its chi^2 per layer against the
        // imposed (linear) flow, sum_b n_b <c_x>_b^2 / (T/m) / B: about 1 for a linear profile with
        // thermal noise, far above where the profile has lost linearity (banding, clustering).
        std::vector<double> sum(bins_, 0.0), count(bins_, 0.0);
        for (std::size_t i = 0; i < c.position.size(); ++i) {
            const auto b = std::min(bins_ - 1, static_cast<std::size_t>(c.position[i].y / L * static_cast<double>(bins_)));
            sum[b] += c.velocity[i].x;
            count[b] += 1.0;
        }
        double chi2 = 0.0;
        for (std::size_t b = 0; b < bins_; ++b) {
            const double mean = count[b] > 0.0 ? sum[b] / count[b] : 0.0;
            if (temp > 0.0) chi2 += count[b] * mean * mean / temp;
            sum[b] = mean * units_.velocity;
        }
        sink.vector("velocity_profile", c.step, t, sum, "m/s");
        sink.scalar("profile_chi2", c.step, t, chi2 / static_cast<double>(bins_), "");
        sink.scalar("boundary_work", c.step, t, c.counters.injected_energy * units_.energy(), "J");
    }

private:
    Units units_;
    double rate_, n_;
    std::size_t bins_;
    bool written_ = false;
};

// g(r) under shear: every pair of up to kReferences spheres (every stride-th) with all others, with the
// sheared minimum image at the sample's offset (the cell scans of the periodic observer assume plain
// periodic images). O(N refs) per sample.
class ShearedPairCorrelation final : public Observer {
public:
    static constexpr std::size_t kReferences = 2000;
    explicit ShearedPairCorrelation(const Scene& s)
        : units_(s.units()), every_(static_cast<std::size_t>(s.observers.every)),
          bins_(static_cast<std::size_t>(s.observers.pair_bins)),
          range_(std::min(s.observers.pair_range, 0.5 * s.derived.box_side / s.particles.diameter)),
          rate_(s.shear.rate * s.units().time()) {}
    std::string_view name() const override { return "pair_correlation"; }
    void sample(const SampleContext& c, ObservableSink& sink) override {
        if (c.index % every_ != 0) return;
        const double width = range_ / static_cast<double>(bins_);
        write_pair_r_grid(sink, bins_, width, units_.length, r_written_);
        const LeesEdwards le{c.box_side, rate_};
        const double o = le.offset(c.time);
        const std::size_t n = c.position.size();
        const std::size_t stride = (n + kReferences - 1) / kReferences;
        std::vector<double> hist(bins_, 0.0);
        const double r2max = range_ * range_;
        std::size_t refs = 0;
        for (std::size_t i = 0; i < n; i += stride, ++refs)
            for (std::size_t j = 0; j < n; ++j) {
                if (j == i) continue;
                Vec3 d = c.position[j] - c.position[i];
                le.minimum_image(d, o);
                const double r2 = norm2(d);
                if (r2 < r2max) hist[static_cast<std::size_t>(std::sqrt(r2) / width)] += 1.0;
            }
        const double density = static_cast<double>(n) / (c.box_side * c.box_side * c.box_side);
        for (std::size_t b = 0; b < bins_; ++b) hist[b] /= static_cast<double>(refs) * density * pair_shell_volume(b, width);
        sink.vector("pair_distribution", c.step, c.time * units_.time(), hist, "");
    }

private:
    Units units_;
    std::size_t every_, bins_;
    double range_, rate_;
    bool r_written_ = false;
};

} // namespace

std::unique_ptr<Observer> make_shear(const Scene& s) { return std::make_unique<Shear>(s); }
std::unique_ptr<Observer> make_sheared_pair_correlation(const Scene& s) {
    return std::make_unique<ShearedPairCorrelation>(s);
}

} // namespace gg::observers
