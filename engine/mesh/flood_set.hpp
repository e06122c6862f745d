#pragma once
/// FloodSet: the visited set of one flood over a vertex star. The stars of a tet mesh hold a few dozen
/// tets, so the set is 256 slots of open addressing on the stack, cleared when constructed (1 KB of
/// vector stores) — cheaper per insert than the general EpochSet, whose table outlives the flood. Past
/// kSlots / 2 keys it moves its keys into the caller's EpochSet and continues there, so any star size
/// works.
#include <algorithm>
#include <cstdint>

#include "core/epoch_set.hpp"
#include "core/ids.hpp"

namespace hexc {

class FloodSet {
public:
    /// `spill` is used (begin() included) only if the flood outgrows the local table.
    explicit FloodSet(EpochSet& spill) : spill_(spill) { std::fill_n(slot_, kSlots, NONE); }
    FloodSet(const FloodSet&) = delete;
    FloodSet& operator=(const FloodSet&) = delete;

    /// Pre: key != NONE. Returns true when key was not in the set yet.
    bool insert(std::uint32_t key) {
        if (spilled_) [[unlikely]] return spilled_insert(key);
        for (std::uint32_t i = (key * 2654435761u) >> kShift;; i = (i + 1) & (kSlots - 1)) {
            if (slot_[i] == key) return false;
            if (slot_[i] == NONE) {
                if (++count_ > kSlots / 2) [[unlikely]] return spill_and_insert(key);
                slot_[i] = key;
                return true;
            }
        }
    }

private:
    static constexpr std::uint32_t kSlots = 256;
    static constexpr int kShift = 24;  // the top 8 bits of the multiplicative hash index kSlots slots

    // Out of line and cold: inlined, the EpochSet paths crowd the flood loops' registers.
    [[gnu::noinline, gnu::cold]] bool spilled_insert(std::uint32_t key) { return spill_.insert(key); }
    [[gnu::noinline, gnu::cold]] bool spill_and_insert(std::uint32_t key) {
        spill_.begin();
        for (const std::uint32_t x : slot_)
            if (x != NONE) spill_.insert(x);
        spilled_ = true;
        return spill_.insert(key);
    }

    std::uint32_t slot_[kSlots];
    std::uint32_t count_ = 0;
    bool spilled_ = false;
    EpochSet& spill_;
};

}  // namespace hexc
