#pragma once
// An allocator for the engines' large arrays. Arrays of 2 MiB or more are aligned to 2 MiB and
// marked for transparent huge pages (Linux madvise; a hint the kernel may ignore), so that the
// random accesses of large systems miss the TLB far less often; smaller ones are aligned to a
// cache line, so that 64-byte records never straddle two lines.
#include <cstddef>
#include <new>
#include <vector>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace gg {

template <class T> struct HugePageAllocator {
    using value_type = T;
    static constexpr std::size_t kHuge = std::size_t{2} << 20;
    static constexpr std::size_t kLine = alignof(T) > 64 ? alignof(T) : 64;

    HugePageAllocator() = default;
    template <class U> HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

    T* allocate(std::size_t n) {
        const std::size_t bytes = n * sizeof(T);
        if (bytes < kHuge) return static_cast<T*>(::operator new(bytes, std::align_val_t{kLine}));
        void* p = ::operator new(rounded(bytes), std::align_val_t{kHuge});
#if defined(__linux__) && defined(MADV_HUGEPAGE)
        madvise(p, rounded(bytes), MADV_HUGEPAGE); // failure just leaves ordinary pages
#endif
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t n) noexcept {
        const std::size_t bytes = n * sizeof(T);
        if (bytes < kHuge) ::operator delete(p, std::align_val_t{kLine});
        else ::operator delete(p, std::align_val_t{kHuge});
    }
    template <class U> bool operator==(const HugePageAllocator<U>&) const noexcept { return true; }

private:
    static std::size_t rounded(std::size_t bytes) { return (bytes + kHuge - 1) / kHuge * kHuge; }
};

/// A std::vector on huge pages where it is large (see HugePageAllocator).
template <class T> using BigVector = std::vector<T, HugePageAllocator<T>>;

} // namespace gg
