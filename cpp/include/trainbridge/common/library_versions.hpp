#pragma once
// Versions of the third-party libraries the core is linked against (for reports and diagnostics).
#include <array>

namespace trainbridge {

// CHOLMOD (SuiteSparse) version (major, minor, patch) of the linked library.
std::array<int, 3> cholmod_version();

}  // namespace trainbridge
