#include "radiosity/form_factors.h"

#include <stdexcept>

namespace radbake::radiosity {

FormFactors compute_form_factors(const mesh::Scene&, const mesh::PatchMesh&,
                                 const FormFactorOptions&, const ProgressFn&) {
    throw std::runtime_error("compute_form_factors is not built yet");
}

}  // namespace radbake::radiosity
