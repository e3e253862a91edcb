#pragma once
// Contrast refinement, the flat method's a posteriori pass (issue 10, "shadow boundaries"):
// after a first solve, the patches across whose edges radiosity changes sharply (shadow and
// penumbra boundaries, the dark strip at a block's foot) are marked to be cut finer, and the
// bake is solved again on the refined patches. The method and its measurements:
// docs/radiosity.md, "Contrast refinement".
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/math.h"
#include "mesh/patches.h"

namespace radbake::radiosity {

struct ContrastMarks {
    /// The patches whose contrast reached the threshold, highest contrast first.
    std::vector<std::uint32_t> order;
    /// Per patch: half its longest edge, what a marked patch is cut down to.
    std::vector<float> half_edge;

    /// Per patch bounds for mesh::refine_patches with the first `k` of `order` marked (0 for
    /// the others).
    std::vector<float> bounds(std::size_t k) const;
};

/// Contrast of patch i against patch j, which shares an edge with it that is not a contact
/// edge: |Y_i - Y_j| / (mean(Y_i, Y_j) + floor), Y the luminance of one side's radiosity, the
/// larger over both sides; floor = 1e-3 x the mean luminance of all sides, so black next to
/// black is no contrast. Patches whose contrast against any neighbour reaches `threshold` are
/// marked (threshold 0: none). `radiosity` holds 2 entries per patch (front, back).
/// Deterministic.
ContrastMarks mark_contrast(const mesh::PatchMesh& patches, const std::vector<Rgb>& radiosity,
                            float threshold);

}  // namespace radbake::radiosity
