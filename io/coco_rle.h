// COCO run-length encoding of a binary mask (cocodataset.org "Data format",
// the uncompressed form): `counts` alternate runs of 0 and 1 over the pixels
// in column-major order (down each column, then the next), starting with a run
// of 0 (possibly empty); `size` is [height, width].
#pragma once

#include <cstdint>
#include <vector>

namespace sgcal {

struct MaskRle {
  int height = 0, width = 0;
  std::vector<std::uint32_t> counts;
  std::uint64_t area = 0;           // pixels set
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // bounding box of the pixels set (x1 < x0 when empty)
};

// Pixels of the row-major `labels` (width x height) equal to `label`.
MaskRle EncodeMaskRle(const std::vector<std::uint8_t>& labels, int width, int height, std::uint8_t label);

}  // namespace sgcal
