#pragma once
// The block average of the velocity histograms, shared by the equal-sphere and the mixture
// observers (distributions.cpp, mixture.cpp): every sample adds its normalised histograms, every
// observers.every-th sample writes the block's means and starts a new block.
#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "observer.hpp"

namespace gg::observers {

struct VelocityBlock {
    static constexpr double kRange = 6.0; // in units of sqrt(T/m)
    std::vector<double> comp, speed;      // the block's sums, `size` bins each
    std::uint64_t count = 0;              // samples in the block
    bool edges_written = false;

    /// The bin edges of `bins` bins (once).
    void write_edges(ObservableSink& sink, std::size_t bins) {
        if (edges_written) return;
        std::vector<double> ce(bins + 1), se(bins + 1);
        for (std::size_t b = 0; b <= bins; ++b) {
            ce[b] = -kRange + 2.0 * kRange * static_cast<double>(b) / static_cast<double>(bins);
            se[b] = kRange * static_cast<double>(b) / static_cast<double>(bins);
        }
        sink.fixed("velocity_component_edges", ce, "");
        sink.fixed("speed_edges", se, "");
        edges_written = true;
    }
    /// Writes the block's means under the two names and starts a new block.
    void write(const SampleContext& c, ObservableSink& sink, double t, std::string_view comp_name,
               std::string_view speed_name) {
        std::vector<double> mc(comp.size()), ms(speed.size());
        for (std::size_t b = 0; b < comp.size(); ++b) {
            mc[b] = comp[b] / count;
            ms[b] = speed[b] / count;
        }
        sink.vector(comp_name, c.step, t, mc, "");
        sink.vector(speed_name, c.step, t, ms, "");
        sink.scalar("velocity_distribution_block", c.step, t, static_cast<double>(count), "");
        std::fill(comp.begin(), comp.end(), 0.0);
        std::fill(speed.begin(), speed.end(), 0.0);
        count = 0;
    }
    void save(CheckpointWriter& w, const std::string& prefix) const {
        w.put_vector(prefix + ".comp", comp);
        w.put_vector(prefix + ".speed", speed);
        w.put(prefix + ".count", count);
    }
    /// `size`: the bins the accumulators must have (or none, before the first sample); `message`
    /// says what is wrong otherwise.
    void load(const CheckpointReader& r, const std::string& prefix, std::size_t size, const std::string& message) {
        comp = r.get_vector<double>(prefix + ".comp");
        speed = r.get_vector<double>(prefix + ".speed");
        r.require((comp.empty() || comp.size() == size) && speed.size() == comp.size(),
                  message);
        count = r.get<std::uint64_t>(prefix + ".count");
    }
};

} // namespace gg::observers
