#pragma once
/// SmallMap: an open-addressing map uint32 -> uint32 for the few dozen keys of a local star.
/// clear() costs O(keys inserted), so an operation can reuse one instance without a global reset.
#include <cstdint>
#include <vector>

#include "core/ids.hpp"

namespace hexc {

class SmallMap {
public:
    /// Pre: key != NONE. Returns the stored value (the existing one if the key was present).
    std::uint32_t insert(std::uint32_t key, std::uint32_t value) {
        if (2 * (used_.size() + 1) > keys_.size()) grow();
        const std::uint32_t i = probe(key);
        if (keys_[i] == NONE) {
            keys_[i] = key;
            vals_[i] = value;
            used_.push_back(i);
        }
        return vals_[i];
    }
    /// NONE when absent.
    [[nodiscard]] std::uint32_t find(std::uint32_t key) const {
        if (keys_.empty()) return NONE;
        const std::uint32_t i = probe(key);
        return keys_[i] == NONE ? NONE : vals_[i];
    }
    [[nodiscard]] bool contains(std::uint32_t key) const { return find(key) != NONE; }
    [[nodiscard]] std::size_t size() const { return used_.size(); }
    void clear() {
        for (const std::uint32_t i : used_) keys_[i] = NONE;
        used_.clear();
    }

private:
    [[nodiscard]] std::uint32_t probe(std::uint32_t key) const {
        const auto mask = static_cast<std::uint32_t>(keys_.size() - 1);
        std::uint32_t i = (key * 2654435761u) & mask;
        while (keys_[i] != NONE && keys_[i] != key) i = (i + 1) & mask;
        return i;
    }
    void grow() {
        std::vector<std::uint32_t> k = std::move(keys_), v = std::move(vals_);
        const std::size_t n = k.empty() ? 64 : 2 * k.size();
        keys_.assign(n, NONE);
        vals_.assign(n, NONE);
        used_.clear();
        for (std::size_t i = 0; i < k.size(); ++i)
            if (k[i] != NONE) insert(k[i], v[i]);
    }
    std::vector<std::uint32_t> keys_, vals_, used_;
};

}  // namespace hexc
