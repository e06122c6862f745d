#pragma once
/// The critical entities of paper App. B (with the definitions of Brückler et al. 2022a it extends), read
/// off the flag_critical marks complex/critical.hpp sets:
///   region  a maximal set of critical patches (boundary, feature) connected through non-critical arcs;
///   link    a maximal chain of critical arcs (singular, feature, boundary crease) connected through
///           non-critical nodes (it may be a loop or a cycle);
///   node    every critical node is an entity of its own (an isolated one is a zero-length link).
/// A quantization must keep distinct entities apart (separation.hpp) and give every link length >= 1.
/// Entities are numbered regions first (by smallest patch), then links (by smallest arc), then nodes
/// (by id): deterministic.
#include <cstdint>
#include <string>
#include <vector>

#include "complex/complex.hpp"

namespace hexc {

struct CriticalEntities {
    enum class Kind : std::uint8_t { region, link, node };
    std::vector<Kind> kind;          ///< per entity
    std::vector<std::uint32_t> rep;  ///< per entity: its smallest patch / arc / node id
    std::vector<std::vector<Arc>> link_arcs;  ///< per entity: the arcs of a link (empty otherwise)
    /// Closure membership: the entities whose closed image contains the cell (a region holds its
    /// patches, their arcs and nodes; a link its arcs and their end nodes; a node itself). Sorted.
    std::vector<std::vector<std::uint32_t>> node_in, arc_in, patch_in;

    [[nodiscard]] std::uint32_t size() const { return static_cast<std::uint32_t>(kind.size()); }
    /// "region of patch 3", "link of arc 7", "node 12".
    [[nodiscard]] std::string name(std::uint32_t e) const;
};

/// The distinct arcs on the patches of region e, sorted. Cost: O(patches · cycle length).
[[nodiscard]] std::vector<Arc> region_arcs(const Complex& cx, const CriticalEntities& ce, std::uint32_t e);

/// Pre: mark_critical has run (build_complex does it), incidence is current.
/// Cost: O(cells + cycle lengths).
[[nodiscard]] CriticalEntities critical_entities(const Complex& cx);

}  // namespace hexc
