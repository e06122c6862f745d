#pragma once
/// ByteSource: the fuzzer's input as a stream of small integers, so one decoder serves both drivers.
/// Either a finite byte span (libFuzzer, corpus files: reading past the end yields 0 and sets
/// exhausted()) or an endless std::mt19937_64 stream (the seeded replay driver; mt19937_64 is fully
/// specified by the standard, so a seed names the same byte stream on every platform).
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>

namespace hexc::fuzz {

class ByteSource {
public:
    explicit ByteSource(std::span<const std::uint8_t> data) : data_(data) {}
    explicit ByteSource(std::uint64_t seed) : endless_(true), rng_(seed) {}

    std::uint8_t u8() {
        ++consumed_;
        if (endless_) {
            if (avail_ == 0) {
                word_ = rng_();
                avail_ = 8;
            }
            const auto b = static_cast<std::uint8_t>(word_ & 0xffu);
            word_ >>= 8;
            --avail_;
            return b;
        }
        if (pos_ < data_.size()) return data_[pos_++];
        exhausted_ = true;
        return 0;
    }
    std::uint16_t u16() {
        const std::uint16_t lo = u8();
        return static_cast<std::uint16_t>(lo | (std::uint16_t{u8()} << 8));
    }
    std::uint32_t u32() {
        const std::uint32_t lo = u16();
        return lo | (std::uint32_t{u16()} << 16);
    }
    /// An index in [0, n), n > 0, from as few bytes as n needs (modulo bias is fine for fuzzing).
    std::uint32_t below(std::uint32_t n) {
        if (n <= 256) return u8() % n;
        if (n <= 65536) return u16() % n;
        return u32() % n;
    }

    [[nodiscard]] bool endless() const { return endless_; }
    /// A finite source was read past its end (the value read was 0).
    [[nodiscard]] bool exhausted() const { return exhausted_; }
    [[nodiscard]] std::size_t consumed() const { return consumed_; }

private:
    std::span<const std::uint8_t> data_;
    std::size_t pos_ = 0;
    bool endless_ = false;
    bool exhausted_ = false;
    std::mt19937_64 rng_;
    std::uint64_t word_ = 0;
    int avail_ = 0;
    std::size_t consumed_ = 0;
};

}  // namespace hexc::fuzz
