#include "param/transition.hpp"

#include "core/str.hpp"

namespace hexc {

Vec3Q rotate(RotId r, const Vec3Q& x) {
    const Rotation& R = kCubeRotations[r];
    Vec3Q out;
    for (int i = 0; i < 3; ++i) out[i] = R.sign[i] < 0 ? mpq_class(-x[R.src[i]]) : x[R.src[i]];
    return out;
}

Vec3Q map_point(const Transition& tr, const Vec3Q& x) {
    Vec3Q out = rotate(tr.rot, x);
    for (int i = 0; i < 3; ++i) out[i] += tr.shift[i];
    return out;
}

Transition chain(const Transition& a, const Transition& b) {
    Transition out{rot_chain(a.rot, b.rot), map_point(b, a.shift)};
    return out;
}

Transition inverse(const Transition& a) {
    Transition out;
    out.rot = rot_inverse(a.rot);
    const Vec3Q s = rotate(out.rot, a.shift);
    for (int i = 0; i < 3; ++i) out.shift[i] = -s[i];
    return out;
}

std::optional<Transition> fit_transition(const std::array<Vec3Q, 3>& x, const std::array<Vec3Q, 3>& y) {
    if (x == y) return Transition{};
    std::array<Vec3Q, 2> dx, dy, ndy;  // edge vectors; ndy = -dy, so no comparison allocates
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 3; ++i) {
            dx[k][i] = x[k + 1][i] - x[0][i];
            dy[k][i] = y[k + 1][i] - y[0][i];
            ndy[k][i] = -dy[k][i];
        }
    for (RotId r = 0; r < 24; ++r) {
        const Rotation& R = kCubeRotations[r];
        bool ok = true;
        for (int k = 0; k < 2 && ok; ++k)
            for (int i = 0; i < 3 && ok; ++i)
                ok = dx[k][R.src[i]] == (R.sign[i] < 0 ? ndy : dy)[k][i];
        if (!ok) continue;
        Transition t{r, {}};
        const Vec3Q rx = rotate(r, x[0]);
        for (int i = 0; i < 3; ++i) t.shift[i] = y[0][i] - rx[i];
        return t;
    }
    return std::nullopt;
}

std::string to_string(const Vec3Q& x) { return str('(', x[0], ' ', x[1], ' ', x[2], ')'); }

std::string to_string(const Transition& tr) {
    return str("rotation ", rot_name(tr.rot), ", shift ", to_string(tr.shift));
}

}  // namespace hexc
