#pragma once
// radbake's own check of a .vtp (VTK XML PolyData) before VTK's XML reader sees it: VTK trusts the
// sizes, offsets and indices a file declares, and a corrupted file can make it read out of bounds
// or loop for minutes. check_vtp accepts the files VTK 9 writes (ascii, inline binary, appended
// raw or base64; uncompressed or zlib) when everything they declare is backed by their bytes.
#include <string>
#include <string_view>

namespace radbake::tools {

/// Throws InputError "name: ..." (with a line where there is one) unless `bytes` is one
/// PolyData piece whose XML has only the elements of a PolyData file, whose every array decodes
/// to exactly the size its piece declares (zlib blocks are inflated to check them), whose points
/// are finite, whose cells index existing points, and whose cell data has a 3-component
/// floating-point "radiance" array, as radbake's bakes do (docs/bake-format.md).
void check_vtp(std::string_view bytes, const std::string& name);

}  // namespace radbake::tools
