// Human-readable description of a scene (what `sgcal scene show` prints).
#pragma once

#include <string>
#include <vector>

#include "scenes/scene.h"

namespace sgcal {

// `poses` are the resolved pose plan; `source` says where the scene came from.
std::string DescribeScene(const Scene& scene, const std::string& source, const std::vector<Iso3>& poses);

}  // namespace sgcal
