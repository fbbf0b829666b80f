// acceleration_cache.cpp — the least-recently-used store of derived frame
// data (host).
#include "vdbvox/render/accel/acceleration_cache.h"

#include <algorithm>

namespace vdbvox {

AccelerationCache& AccelerationCache::process()
{
    static AccelerationCache cache;
    return cache;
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
