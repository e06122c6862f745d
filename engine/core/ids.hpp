#pragma once
/// Typed 32-bit ids. An Id<Tag> converts to nothing implicitly, so a Vert can never index tet arrays.
#include <compare>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace hexc {

inline constexpr std::uint32_t NONE = std::numeric_limits<std::uint32_t>::max();

template <class Tag>
struct Id {
    std::uint32_t v = NONE;
    constexpr Id() = default;
    constexpr explicit Id(std::uint32_t x) : v(x) {}
    [[nodiscard]] constexpr bool valid() const { return v != NONE; }
    [[nodiscard]] constexpr std::uint32_t idx() const { return v; }
    constexpr auto operator<=>(const Id&) const = default;
};

struct VertTag {};
struct EdgeTag {};
struct HalfFaceTag {};
struct TetTag {};
using Vert = Id<VertTag>;
using Edge = Id<EdgeTag>;
using HalfFace = Id<HalfFaceTag>;  ///< 4*tet + local face; the face opposite local vertex lf.
using Tet = Id<TetTag>;

/// Half-face helpers: a half-face is (tet, local face), packed as 4t+lf.
[[nodiscard]] constexpr HalfFace hf(Tet t, int lf) { return HalfFace{4 * t.v + static_cast<std::uint32_t>(lf)}; }
[[nodiscard]] constexpr Tet tet_of(HalfFace h) { return Tet{h.v >> 2}; }
[[nodiscard]] constexpr int lf_of(HalfFace h) { return static_cast<int>(h.v & 3u); }

/// A std::vector indexable only by its id type.
template <class IdT, class T>
class IdVec {
public:
    IdVec() = default;
    explicit IdVec(std::size_t n, const T& x = T{}) : d_(n, x) {}
    T& operator[](IdT i) { return d_[i.v]; }
    const T& operator[](IdT i) const { return d_[i.v]; }
    [[nodiscard]] std::size_t size() const { return d_.size(); }
    void resize(std::size_t n, const T& x = T{}) { d_.resize(n, x); }
    void reserve(std::size_t n) { d_.reserve(n); }
    void push_back(const T& x) { d_.push_back(x); }
    void clear() { d_.clear(); }
    [[nodiscard]] std::size_t capacity() const { return d_.capacity(); }
    std::vector<T>& raw() { return d_; }
    const std::vector<T>& raw() const { return d_; }

private:
    std::vector<T> d_;
};

}  // namespace hexc

template <class Tag>
struct std::hash<hexc::Id<Tag>> {
    std::size_t operator()(hexc::Id<Tag> i) const noexcept { return std::hash<std::uint32_t>{}(i.v); }
};
