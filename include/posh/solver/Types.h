#pragma once
/// @file
/// Identifiers shared by the sparse least-squares core.

#include <cstdint>
#include <limits>

namespace posh::solver {

/// Stable identifier of a variable block. Chosen by the caller; unique within a Problem. A key
/// stays valid (and keeps naming the same variable) while other variables are added or removed.
using Key = std::uint64_t;

/// Stable identifier of a factor, handed out by Problem::addFactor; never reused by a Problem.
using FactorId = std::uint64_t;

/// Returned where no factor exists.
inline constexpr FactorId kInvalidFactorId = std::numeric_limits<FactorId>::max();

}  // namespace posh::solver
