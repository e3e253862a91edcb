#pragma once
// The second, independent form-factor estimator: area-to-area Monte Carlo integration with shadow
// rays between point pairs, F_ij = (1/A_i) int_Ai int_Aj cos_i cos_j / (pi r^2) V dA_j dA_i.
// Slow (it works pair by pair); for tests and small scenes.
#include <cstdint>
#include <memory>

#include "mesh/patches.h"

namespace radbake::radiosity {

class RayScene;

struct AreaFormFactorOptions {
    int samples = 1 << 16;  ///< point pairs (stratified on both patches)
    std::uint64_t seed = 1;
    bool visibility = true;  ///< trace shadow rays against all patches
};

/// Holds the patches' ray scene, so many pairs can be estimated without rebuilding it.
class AreaFormFactor {
public:
    explicit AreaFormFactor(const mesh::PatchMesh& patches);
    ~AreaFormFactor();
    AreaFormFactor(AreaFormFactor&&) noexcept;

    /// F from unknown `from` to unknown `to` (u = 2 * patch + side): the fraction of the power
    /// leaving that side of one patch that reaches that side of the other. Throws InputError on
    /// bad options or unknowns out of range.
    double operator()(std::uint32_t from, std::uint32_t to,
                      const AreaFormFactorOptions& options = {}) const;

private:
    const mesh::PatchMesh* m_patches;
    std::unique_ptr<RayScene> m_rays;
};

}  // namespace radbake::radiosity
