#include "mesh/obj_reader.h"

#include <algorithm>
#include <array>
#include <optional>
#include <string_view>

#include "mesh/errors.h"
#include "mesh/line_reader.h"

namespace radbake::mesh {
namespace {

bool one_of(std::string_view word, std::initializer_list<std::string_view> words) {
    return std::find(words.begin(), words.end(), word) != words.end();
}

// Free-form geometry statements of the OBJ specification; radbake reads polygons only.
bool is_free_form(std::string_view word) {
    return one_of(word, {"cstype", "deg", "bmat", "step", "curv", "curv2", "surf", "parm", "trim",
                         "hole", "scrv", "sp", "end", "con", "ctech", "stech", "vp"});
}

// Statements that carry nothing radbake uses (grouping, smoothing, display attributes, lines).
bool is_ignored_obj(std::string_view word) {
    return one_of(word, {"o", "g", "s", "mg", "l", "p", "lod", "usemap", "maplib", "shadow_obj",
                         "trace_obj", "bevel", "c_interp", "d_interp"});
}

// Resolves one OBJ index (1-based, or negative: relative to the `count` elements read so far).
std::uint32_t resolve_index(const LineReader& in, std::string_view token, std::size_t count,
                            std::string_view kind) {
    const std::int64_t index = in.to_int(token, std::string(kind) + " index");
    const std::int64_t n = static_cast<std::int64_t>(count);
    const std::int64_t resolved = index < 0 ? n + index : index - 1;
    if (index == 0 || resolved < 0 || resolved >= n) {
        const std::string plural = kind == "face"                 ? "vertices"
                                   : kind == "texture coordinate" ? "texture coordinates"
                                                                  : "normals";
        in.fail(std::string(kind) + " index " + std::to_string(index) + " out of range (" +
                std::to_string(count) + " " + plural + ")");
    }
    return static_cast<std::uint32_t>(resolved);
}

}  // namespace

PolygonModel read_obj(const std::filesystem::path& path) {
    LineReader in(path);
    PolygonModel model;
    model.path = path;
    std::size_t texcoord_count = 0;
    std::size_t normal_count = 0;
    std::uint32_t slot = 0;
    bool slot_known = false;  // no usemtl yet: faces get the "" slot, made on first use

    auto slot_for = [&](const std::string& name, int line) {
        for (std::size_t i = 0; i < model.material_names.size(); ++i) {
            if (model.material_names[i] == name) return static_cast<std::uint32_t>(i);
        }
        model.material_names.push_back(name);
        model.material_line.push_back(line);
        return static_cast<std::uint32_t>(model.material_names.size() - 1);
    };

    while (in.next()) {
        const auto& t = in.tokens();
        if (t.empty()) continue;
        const std::string_view word = t[0];
        const std::size_t args = t.size() - 1;
        if (word == "v") {
            if (args != 3 && args != 4 && args != 6 && args != 7) {
                in.fail("vertex needs 3 coordinates (optionally w or an RGB colour), got " +
                        std::to_string(args) + " values");
            }
            Point3 p;
            for (int a = 0; a < 3; ++a) p[a] = in.to_float(t[1 + a], "vertex coordinate");
            for (std::size_t a = 4; a <= args; ++a) in.to_float(t[a], "vertex value");
            model.positions.push_back(p);
        } else if (word == "vt") {
            if (args < 1 || args > 3) in.fail("texture coordinate needs 1 to 3 values");
            Vec2 uv = Vec2::Zero();
            for (std::size_t a = 1; a <= args; ++a) {
                const float value = in.to_float(t[a], "texture coordinate");
                if (a <= 2) uv[static_cast<Eigen::Index>(a - 1)] = value;
            }
            model.texcoords.push_back(uv);
            ++texcoord_count;
        } else if (word == "vn") {
            if (args != 3) in.fail("normal needs 3 values, got " + std::to_string(args));
            for (std::size_t a = 1; a <= args; ++a) in.to_float(t[a], "normal component");
            ++normal_count;
        } else if (word == "f") {
            if (args < 3) {
                in.fail("face needs at least 3 vertices, got " + std::to_string(args));
            }
            std::vector<std::uint32_t> face, face_uv;
            face.reserve(args);
            int form = -1;  // 0: v, 1: v/vt, 2: v//vn, 3: v/vt/vn; all corners must agree
            for (std::size_t a = 1; a <= args; ++a) {
                const std::string_view corner = t[a];
                std::array<std::string_view, 3> parts{};
                std::size_t part_count = 0;
                std::size_t start = 0;
                while (true) {
                    const std::size_t slash = corner.find('/', start);
                    if (part_count == 3) in.fail("malformed face corner " + in_quotes(corner));
                    parts[part_count++] = corner.substr(start, slash == std::string_view::npos
                                                                   ? std::string_view::npos
                                                                   : slash - start);
                    if (slash == std::string_view::npos) break;
                    start = slash + 1;
                }
                if (parts[0].empty() || (part_count == 2 && parts[1].empty()) ||
                    (part_count == 3 && parts[2].empty())) {
                    in.fail("malformed face corner " + in_quotes(corner) +
                            " (expected v, v/vt, v//vn or v/vt/vn)");
                }
                const int corner_form = part_count == 1    ? 0
                                        : part_count == 2  ? 1
                                        : parts[1].empty() ? 2
                                                           : 3;
                if (form >= 0 && corner_form != form) {
                    in.fail("face mixes corner forms (" + in_quotes(corner) + ")");
                }
                form = corner_form;
                face.push_back(resolve_index(in, parts[0], model.positions.size(), "face"));
                if (!parts[1].empty() && part_count >= 2) {
                    face_uv.push_back(
                        resolve_index(in, parts[1], texcoord_count, "texture coordinate"));
                }
                if (part_count == 3) resolve_index(in, parts[2], normal_count, "normal");
            }
            if (!slot_known) {
                slot = slot_for("", in.line_number());
                slot_known = true;
            }
            model.faces.push_back(std::move(face));
            model.face_texcoords.push_back(std::move(face_uv));
            model.face_line.push_back(in.line_number());
            model.face_slot.push_back(slot);
        } else if (word == "usemtl") {
            if (args != 1) in.fail("usemtl needs one material name");
            slot = slot_for(std::string(t[1]), in.line_number());
            slot_known = true;
        } else if (word == "mtllib") {
            // The OBJ format allows several libraries on one line, but exporters also write file
            // names with spaces: the whole rest of the line is one name if such a file exists.
            const std::string_view name = in.rest();
            if (name.empty()) in.fail("mtllib needs a file name");
            std::error_code ec;
            const std::filesystem::path whole = path.parent_path() / std::string(name);
            if (args == 1 || std::filesystem::exists(whole, ec)) {
                model.material_libraries.push_back(whole);
                model.material_library_line.push_back(in.line_number());
            } else {
                for (std::size_t a = 1; a <= args; ++a) {
                    model.material_libraries.push_back(path.parent_path() / std::string(t[a]));
                    model.material_library_line.push_back(in.line_number());
                }
            }
        } else if (is_ignored_obj(word)) {
            continue;
        } else if (is_free_form(word)) {
            in.fail("free-form geometry (" + std::string(word) + ") is not supported");
        } else {
            in.fail("unknown statement " + in_quotes(word));
        }
    }
    return model;
}

namespace {

// Builder for one `newmtl` block: remembers the lines of the values it must check later, when the
// material type (which depends on illum, d and Ni) is known.
struct MtlBlock {
    std::string name;
    int line = 0;
    std::optional<Rgb> kd, ks, ke;
    int kd_line = 0, ks_line = 0, ke_line = 0;
    std::optional<int> illum;
    std::optional<float> ni;
    int ni_line = 0;
    float dissolve = 1.0f;
    std::filesystem::path map_kd, map_ke;
    int map_kd_line = 0, map_ke_line = 0;
    bool map_kd_clamp = false, map_ke_clamp = false;
};

// `map_Kd [-options] file`: the file is the last token (names with spaces are not supported);
// of the options only `-clamp on|off` matters to radbake, the others (-o, -s, -bm, ...) are
// skipped with their arguments by taking the last token.
void read_map(const LineReader& in, const std::filesystem::path& mtl, std::filesystem::path& file,
              int& line, bool& clamp) {
    const auto& t = in.tokens();
    if (t.size() < 2) in.fail(std::string(t[0]) + " needs a file name");
    clamp = false;
    for (std::size_t i = 1; i + 1 < t.size(); ++i) {
        if (t[i] == "-clamp") clamp = t[i + 1] == "on";
    }
    file = mtl.parent_path() / std::string(t.back());
    line = in.line_number();
}

Rgb read_colour(const LineReader& in, std::string_view key) {
    const auto& t = in.tokens();
    if (t.size() >= 2 && (t[1] == "spectral" || t[1] == "xyz")) {
        in.fail(std::string(key) + ": only RGB colours are supported, not " + std::string(t[1]));
    }
    if (t.size() != 2 && t.size() != 4) {
        in.fail(std::string(key) + " needs 1 or 3 values, got " + std::to_string(t.size() - 1));
    }
    Rgb c;
    for (int i = 0; i < 3; ++i) {
        c[i] = in.to_float(t[t.size() == 2 ? 1 : 1 + i], key);
    }
    return c;
}

float read_scalar(const LineReader& in, std::string_view key) {
    const auto& t = in.tokens();
    // `d -halo 0.5` is a legal form; the halo flag is ignored.
    const std::size_t first = (t.size() == 3 && t[1] == "-halo") ? 2 : 1;
    if (t.size() != first + 1) in.fail(std::string(key) + " needs one value");
    return in.to_float(t[first], key);
}

std::string mtl_rgb_text(const Rgb& c) {
    auto f = [](float v) {
        std::string s = std::to_string(v);
        s.erase(s.find_last_not_of('0') + 1);
        if (s.back() == '.') s.pop_back();
        return s;
    };
    return f(c[0]) + " " + f(c[1]) + " " + f(c[2]);
}

MtlMaterial finish(const MtlBlock& b, const std::filesystem::path& path) {
    auto fail_at = [&](int line, const std::string& message) {
        throw InputError(path.string() + ":" + std::to_string(line) + ": " + message);
    };
    MtlMaterial out;
    out.line = b.line;
    out.map_kd = b.map_kd;
    out.map_ke = b.map_ke;
    out.map_kd_line = b.map_kd_line;
    out.map_ke_line = b.map_ke_line;
    out.map_kd_clamp = b.map_kd_clamp;
    out.map_ke_clamp = b.map_ke_clamp;
    out.has_kd = b.kd.has_value();
    out.has_ke = b.ke.has_value();
    Material& m = out.material;
    m.name = b.name;
    const int illum = b.illum.value_or(2);
    if (illum == 3 || illum == 5) {
        m.type = MaterialType::mirror;
        m.reflectance = b.ks.value_or(Rgb::Ones());
        if ((m.reflectance < 0.0f).any() || (m.reflectance > 1.0f).any()) {
            fail_at(b.ks_line, "mirror reflectance Ks " + mtl_rgb_text(m.reflectance) +
                                   " is outside [0, 1] (material " + in_quotes(b.name) + ")");
        }
    } else if (illum == 4 || illum == 6 || illum == 7 || (b.dissolve < 1.0f && b.ni)) {
        m.type = MaterialType::dielectric;
        m.reflectance = Rgb::Ones();
        m.ior = b.ni.value_or(1.5f);
        if (m.ior <= 0.0f) {
            fail_at(b.ni_line,
                    "index of refraction Ni must be positive (material " + in_quotes(b.name) + ")");
        }
    } else {
        m.type = MaterialType::diffuse;
        m.reflectance = b.kd.value_or(Rgb::Constant(0.8f));
        if ((m.reflectance < 0.0f).any() || (m.reflectance >= 1.0f).any()) {
            fail_at(b.kd_line, "diffuse reflectance Kd " + mtl_rgb_text(m.reflectance) +
                                   " is outside [0, 1) (material " + in_quotes(b.name) + ")");
        }
    }
    if (b.ke) {
        if ((*b.ke < 0.0f).any()) {
            fail_at(b.ke_line, "emission Ke " + mtl_rgb_text(*b.ke) + " is negative (material " +
                                   in_quotes(b.name) + ")");
        }
        if ((*b.ke > 0.0f).any() && m.type != MaterialType::diffuse) {
            fail_at(b.ke_line, "emission Ke is only supported on diffuse materials (material " +
                                   in_quotes(b.name) + ")");
        }
        m.emission = *b.ke;
    }
    return out;
}

// MTL statements without effect on radbake's materials (ambient, shininess, texture maps other
// than map_Kd and map_Ke, PBR extensions).
bool is_ignored_mtl(std::string_view word) {
    return one_of(word, {"Ka", "Ns", "Tf", "sharpness", "bump", "disp", "decal", "refl", "Pr", "Pm",
                         "Ps", "Pc", "Pcr", "aniso", "anisor", "norm"}) ||
           word.substr(0, 4) == "map_";
}

}  // namespace

std::vector<MtlMaterial> read_mtl(const std::filesystem::path& path) {
    LineReader in(path);
    std::vector<MtlMaterial> out;
    std::optional<MtlBlock> block;
    auto close = [&] {
        if (block) out.push_back(finish(*block, path));
        block.reset();
    };
    while (in.next()) {
        const auto& t = in.tokens();
        if (t.empty()) continue;
        const std::string_view word = t[0];
        if (word == "newmtl") {
            close();
            const std::string_view name = in.rest();
            if (name.empty()) in.fail("newmtl needs a material name");
            for (const MtlMaterial& m : out) {
                if (m.material.name == name) {
                    in.fail("material " + in_quotes(name) + " is already defined on line " +
                            std::to_string(m.line));
                }
            }
            block = MtlBlock{};
            block->name = std::string(name);
            block->line = in.line_number();
            continue;
        }
        if (word == "map_Kd" || word == "map_Ke") {
            if (!block) in.fail(in_quotes(word) + " before any newmtl");
            if (word == "map_Kd") {
                read_map(in, path, block->map_kd, block->map_kd_line, block->map_kd_clamp);
            } else {
                read_map(in, path, block->map_ke, block->map_ke_line, block->map_ke_clamp);
            }
            continue;
        }
        if (is_ignored_mtl(word)) continue;
        if (!block) in.fail(in_quotes(word) + " before any newmtl");
        if (word == "Kd") {
            block->kd = read_colour(in, "Kd");
            block->kd_line = in.line_number();
        } else if (word == "Ks") {
            block->ks = read_colour(in, "Ks");
            block->ks_line = in.line_number();
        } else if (word == "Ke") {
            block->ke = read_colour(in, "Ke");
            block->ke_line = in.line_number();
        } else if (word == "Ni") {
            block->ni = read_scalar(in, "Ni");
            block->ni_line = in.line_number();
        } else if (word == "d") {
            block->dissolve = read_scalar(in, "d");
        } else if (word == "Tr") {
            block->dissolve = 1.0f - read_scalar(in, "Tr");
        } else if (word == "illum") {
            if (t.size() != 2) in.fail("illum needs one integer");
            const std::int64_t model = in.to_int(t[1], "illum");
            if (model < 0 || model > 10) in.fail("illum must be 0 to 10");
            block->illum = static_cast<int>(model);
        } else {
            in.fail("unknown statement " + in_quotes(word));
        }
    }
    close();
    return out;
}

}  // namespace radbake::mesh
