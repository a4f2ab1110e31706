#include "trainbridge/common/library_versions.hpp"

#include <cholmod.h>

namespace trainbridge {

std::array<int, 3> cholmod_version() {
  std::array<int, 3> v{};
  ::cholmod_version(v.data());
  return v;
}

}  // namespace trainbridge
