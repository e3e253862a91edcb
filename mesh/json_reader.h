#pragma once
// Scene-file JSON: parsing with positions in syntax errors, and checked access to values with
// their key path in every message ("scene.json: objects[2].transform.scale: ...").
// Used by the scene loader only; nlohmann's types stay out of the public scene headers.
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "mesh/math.h"

namespace radbake::mesh {

/// ordered_json keeps the file's key order (materials are indexed in the order they are written).
using Json = nlohmann::ordered_json;

/// Deepest nesting of arrays and objects a scene file may have: 256 levels is 127 nested groups
/// (each an object holding an array), far more than a scene graph needs, and little enough stack
/// for the scene loader's recursion even in a sanitized build.
inline constexpr std::size_t k_max_json_depth = 256;

/// Reads and parses a JSON file. Throws InputError "file: cannot open ...",
/// "file:line:column: arrays and objects nested deeper than 256 levels",
/// "file:line:column: <nlohmann's reason>" for syntax errors and numbers beyond double range,
/// and "file: key.path: duplicate key" for a key given twice in one object.
Json read_json_file(const std::filesystem::path& path);

/// Parses `text` as the contents of `file` (for messages), with the errors of read_json_file.
Json parse_json(const std::string& text, const std::string& file);

/// Typed access to JSON values; every failure throws InputError "file: key: message".
class JsonChecker {
public:
    explicit JsonChecker(std::string file) : m_file(std::move(file)) {}

    [[noreturn]] void fail(const std::string& key, const std::string& message) const;

    void expect_object(const Json& j, const std::string& key) const;
    /// `j` is an object whose keys are all in `allowed`.
    void check_keys(const Json& j, const std::string& key,
                    std::initializer_list<std::string_view> allowed) const;
    /// A number that is finite in single precision.
    double number(const Json& j, const std::string& key) const;
    /// An integer in [1, 2^20].
    int positive_int(const Json& j, const std::string& key) const;
    /// [x, y, z] of numbers finite in single precision.
    Eigen::Vector3d vec3(const Json& j, const std::string& key) const;
    /// vec3 whose components are at most k_max_coordinate in magnitude (a point in the scene).
    Eigen::Vector3d point(const Json& j, const std::string& key) const;
    /// An RGB value: one number (grey) or [r, g, b].
    Rgb rgb(const Json& j, const std::string& key) const;
    std::string string(const Json& j, const std::string& key) const;

    /// Key paths: child("objects[2]", "mesh") is "objects[2].mesh", index("objects", 2) is
    /// "objects[2]".
    static std::string child(const std::string& key, std::string_view name);
    static std::string index(const std::string& key, std::size_t i);

    const std::string& file() const { return m_file; }

private:
    std::string m_file;
};

}  // namespace radbake::mesh
