#pragma once
// CPU time of the process, for the benchmarks' rates.
#include <ctime>

namespace gg::test {
inline double cpu_seconds() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
} // namespace gg::test
