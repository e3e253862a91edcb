#pragma once
// What the libFuzzer harnesses share: the readers take paths, so each input is written into one
// scratch folder per process (under $TMPDIR, removed at exit) under the name the reader expects.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace radbake_fuzz {

inline const std::filesystem::path& scratch_dir() {
    static const std::filesystem::path dir = [] {
        const char* tmp = std::getenv("TMPDIR");
        std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/radbake-fuzz-XXXXXX";
        if (mkdtemp(pattern.data()) == nullptr) std::abort();
        static struct Remover {
            std::filesystem::path path;
            ~Remover() {
                std::error_code ignored;
                std::filesystem::remove_all(path, ignored);
            }
        } remover{pattern};
        return std::filesystem::path(pattern);
    }();
    return dir;
}

/// Writes `bytes` to scratch_dir() / name and returns that path.
inline std::filesystem::path write_input(const std::string& name, std::string_view bytes) {
    const std::filesystem::path path = scratch_dir() / name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) std::abort();
    return path;
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

/// Splits `text` at the first `separator`: the part before it and the part after it (empty
/// when there is none). Harnesses that read two files (OBJ and its MTL) take both from one input.
inline std::pair<std::string_view, std::string_view> split(std::string_view text,
                                                           std::string_view separator) {
    const auto at = text.find(separator);
    if (at == std::string_view::npos) return {text, {}};
    return {text.substr(0, at), text.substr(at + separator.size())};
}

}  // namespace radbake_fuzz
