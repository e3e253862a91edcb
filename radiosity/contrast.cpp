#include "radiosity/contrast.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>

namespace radbake::radiosity {

std::vector<float> ContrastMarks::bounds(std::size_t k) const {
    std::vector<float> out(half_edge.size(), 0.0f);
    for (std::size_t i = 0; i < std::min(k, order.size()); ++i) out[order[i]] = half_edge[order[i]];
    return out;
}

ContrastMarks mark_contrast(const mesh::PatchMesh& patches, const std::vector<Rgb>& radiosity,
                            float threshold) {
    const std::size_t n = patches.patches.size();
    if (radiosity.size() != 2 * n) {
        throw std::invalid_argument("mark_contrast: two radiosities per patch expected");
    }
    ContrastMarks marks;
    marks.half_edge.assign(n, 0.0f);
    for (std::size_t i = 0; i < n; ++i) {
        const mesh::Patch& p = patches.patches[i];
        float longest = 0;
        for (int e = 0; e < 3; ++e) {
            longest = std::max(longest, (patches.positions[p.vertices[e]] -
                                         patches.positions[p.vertices[(e + 1) % 3]])
                                            .norm());
        }
        marks.half_edge[i] = 0.5f * longest;
    }
    if (n == 0 || !(threshold > 0)) return marks;

    std::vector<float> y(2 * n);
    double mean = 0;
    for (std::size_t u = 0; u < 2 * n; ++u) {
        y[u] = std::max(0.0f, luminance(radiosity[u]));
        mean += y[u];
    }
    const float floor = static_cast<float>(1e-3 * mean / double(2 * n));

    // Each shared edge once (from its lower patch); contact edges, resolved discontinuities,
    // have no neighbour across them.
    std::vector<float> contrast(n, 0.0f);
    const std::vector<std::array<std::uint32_t, 3>> neighbours = mesh::edge_neighbours(patches);
    for (std::uint32_t i = 0; i < n; ++i) {
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t j = neighbours[i][static_cast<std::size_t>(e)];
            if (j == mesh::k_no_neighbour || j < i) continue;
            float c = 0;
            for (int side = 0; side < 2; ++side) {
                const float yi = y[2 * i + side], yj = y[2 * j + side];
                c = std::max(c, std::abs(yi - yj) / (0.5f * (yi + yj) + floor));
            }
            contrast[i] = std::max(contrast[i], c);
            contrast[j] = std::max(contrast[j], c);
        }
    }

    for (std::uint32_t i = 0; i < n; ++i) {
        if (contrast[i] >= threshold) marks.order.push_back(i);
    }
    std::stable_sort(marks.order.begin(), marks.order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return contrast[a] > contrast[b]; });
    return marks;
}

}  // namespace radbake::radiosity
