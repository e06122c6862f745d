#pragma once
/// EpochSet: a visited-set for local traversals. Entries are (epoch, key) pairs in a small open-addressing
/// table that stays in L1 for stars of a few dozen elements; begin() starts a new pass in O(1) by bumping
/// the epoch, so nothing is cleared and no per-element array of the mesh size is needed.
#include <algorithm>
#include <cstdint>
#include <vector>

namespace hexc {

class EpochSet {
public:
    /// Starts a new, empty pass.
    void begin() {
        if (slot_.empty()) slot_.assign(256, 0);
        if (++epoch_ == 0) {  // wrapped: forget every old entry
            std::fill(slot_.begin(), slot_.end(), 0);
            epoch_ = 1;
        }
        count_ = 0;
    }
    /// Inserts key; returns true when it was not yet in this pass.
    bool insert(std::uint32_t key) {
        if (2 * (count_ + 1) > slot_.size()) grow();
        const std::uint64_t tagged = (std::uint64_t{epoch_} << 32) | key;
        const auto mask = static_cast<std::uint32_t>(slot_.size() - 1);
        for (std::uint32_t i = (key * 2654435761u) & mask;; i = (i + 1) & mask) {
            if (slot_[i] == tagged) return false;
            if ((slot_[i] >> 32) != epoch_) {
                slot_[i] = tagged;
                ++count_;
                return true;
            }
        }
    }
    [[nodiscard]] bool contains(std::uint32_t key) const {
        const std::uint64_t tagged = (std::uint64_t{epoch_} << 32) | key;
        const auto mask = static_cast<std::uint32_t>(slot_.size() - 1);
        for (std::uint32_t i = (key * 2654435761u) & mask;; i = (i + 1) & mask) {
            if (slot_[i] == tagged) return true;
            if ((slot_[i] >> 32) != epoch_) return false;
        }
    }

private:
    void grow() {
        std::vector<std::uint64_t> old = std::move(slot_);
        slot_.assign(2 * old.size(), 0);
        const std::uint32_t e = epoch_;
        count_ = 0;
        for (const std::uint64_t x : old)
            if ((x >> 32) == e) insert(static_cast<std::uint32_t>(x));
    }
    std::vector<std::uint64_t> slot_;
    std::uint32_t epoch_ = 0;
    std::size_t count_ = 0;
};

}  // namespace hexc
