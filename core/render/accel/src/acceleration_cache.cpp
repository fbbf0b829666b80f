// acceleration_cache.cpp — the least-recently-used store of derived frame
// data (host).
#include "vdbvox/render/accel/acceleration_cache.h"

#include "vdbvox/base/content_stamp.h"

#include <algorithm>
#include <cstddef>

namespace vdbvox {

namespace {

void forgetRetired(uint64_t stamp)
{
    AccelerationCache::process().forget(stamp);
}

} // namespace

AccelerationCache& AccelerationCache::process()
{
    // Never destroyed: volumes destroyed during exit still retire their
    // stamps through the hook.
    static AccelerationCache* const cache = [] {
        auto* made = new AccelerationCache();
        setContentRetiredHook(&forgetRetired);
        return made;
    }();
    return *cache;
}

void AccelerationCache::forget(uint64_t stamp)
{
    std::lock_guard<std::mutex> lock(mMutex);
    for (size_t i = 0; i < mEntries.size();)
        if (mEntries[i].key.stamp == stamp || mEntries[i].key.normals == stamp) {
            mBytes -= mEntries[i].bytes;
            mEntries.erase(mEntries.begin() + std::ptrdiff_t(i));
        } else {
            ++i;
        }
}

void AccelerationCache::drop(const Key& key)
{
    std::lock_guard<std::mutex> lock(mMutex);
    for (size_t i = 0; i < mEntries.size(); ++i)
        if (mEntries[i].key == key) {
            mBytes -= mEntries[i].bytes;
            mEntries.erase(mEntries.begin() + std::ptrdiff_t(i));
            return;
        }
}

std::shared_ptr<const void> AccelerationCache::find(const Key& key)
{
    std::lock_guard<std::mutex> lock(mMutex);
    for (Entry& e : mEntries)
        if (e.key == key) {
            e.lastUse = ++mClock;
            return e.value;
        }
    return nullptr;
}

void AccelerationCache::keep(const Key& key, std::shared_ptr<const void> value, uint64_t bytes)
{
    if (bytes > kCapacityBytes) return;
    std::lock_guard<std::mutex> lock(mMutex);
    for (const Entry& e : mEntries)
        if (e.key == key) return; // another frame built it meanwhile
    while (!mEntries.empty() && (mEntries.size() >= kMaxEntries || mBytes + bytes > kCapacityBytes)) {
        const auto oldest = std::min_element(mEntries.begin(), mEntries.end(),
                                             [](const Entry& a, const Entry& b) { return a.lastUse < b.lastUse; });
        mBytes -= oldest->bytes;
        mEntries.erase(oldest);
    }
    mEntries.push_back({key, std::move(value), bytes, ++mClock});
    mBytes += bytes;
}

size_t AccelerationCache::entries() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    return mEntries.size();
}

uint64_t AccelerationCache::bytes() const
{
    std::lock_guard<std::mutex> lock(mMutex);
    return mBytes;
}

void AccelerationCache::clear()
{
    std::lock_guard<std::mutex> lock(mMutex);
    mEntries.clear();
    mBytes = 0;
}

} // namespace vdbvox
