// uninitialized_allocator.h — an allocator for big arrays of plain records
// that are written in parallel right after they are sized.
//
// Runs on: host (header-only).
//
// Why: std::vector<T>(n) and resize(n) value-initialise every new element in
// one thread.  For the hundreds of megabytes a 512^3 solid or an octree's
// edit list needs, that serial pass is where the pages are first touched, so
// it pays all the page faults (a third of a second for 26 M records on the
// reference machine) before the parallel writer runs.  With this allocator,
// sizing a vector of a trivially copyable type writes nothing and the
// parallel writer touches each page first.  Other types are default-
// constructed as usual.  Only elements the caller writes before reading may
// be created this way: a default-constructed element of such a vector holds
// whatever the memory held.
#pragma once

#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace vdbvox {

template <class T>
struct UninitializedAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = UninitializedAllocator<U>;
    };
    using std::allocator<T>::allocator;
    UninitializedAllocator() noexcept = default;
    template <class U>
    UninitializedAllocator(const UninitializedAllocator<U>&) noexcept
    {}

    /// Value-less construction: nothing for trivially copyable types (their
    /// lifetime begins with the storage; the default member initialisers of,
    /// say, Coord are skipped on purpose), default construction otherwise.
    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>)
    {
        if constexpr (!std::is_trivially_copyable_v<U>) ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args)
    {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

template <class T, class U>
bool operator==(const UninitializedAllocator<T>&, const UninitializedAllocator<U>&) noexcept
{
    return true;
}
template <class T, class U>
bool operator!=(const UninitializedAllocator<T>&, const UninitializedAllocator<U>&) noexcept
{
    return false;
}

/// A vector whose resize() leaves new trivially copyable elements unwritten.
template <class T>
using UninitializedVector = std::vector<T, UninitializedAllocator<T>>;

} // namespace vdbvox
