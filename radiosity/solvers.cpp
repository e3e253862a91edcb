#include "radiosity/solvers.h"

#include <stdexcept>

namespace radbake::radiosity {

RadiositySolution solve(const mesh::PatchMesh&, const FormFactors&, const SolverOptions&,
                        const ProgressFn&) {
    throw std::runtime_error("solve is not built yet");
}

}  // namespace radbake::radiosity
