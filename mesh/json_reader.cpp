#include "mesh/json_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include "mesh/errors.h"
#include "mesh/line_reader.h"
#include "mesh/scene.h"

namespace radbake::mesh {
namespace {

std::string join(std::initializer_list<std::string_view> words) {
    std::string out;
    for (std::string_view w : words) {
        if (!out.empty()) out += ", ";
        out += w;
    }
    return out;
}

std::string type_of(const Json& j) { return j.is_null() ? "null" : j.type_name(); }

std::string describe(const Json& j) {
    if (j.is_array()) return "an array of " + std::to_string(j.size());
    return type_of(j);
}

// "file:line:column" of the 0-based byte `offset` of `text`.
std::string text_position(const std::string& file, const std::string& text, std::size_t offset) {
    offset = std::min(offset, text.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < offset; ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

// nlohmann's what() is "[json.exception.<kind>.<id>] <message>"; keep the message, on one line.
std::string json_message(const std::string& what) {
    std::string why = what;
    if (why.rfind("[json.exception.", 0) == 0) {
        if (const std::size_t close = why.find("] "); close != std::string::npos) {
            why = why.substr(close + 2);
        }
    }
    std::replace(why.begin(), why.end(), '\n', ' ');
    return why;
}

// JSON allows a key twice in one object and nlohmann keeps the last; a scene with a repeated key
// is almost certainly a mistake, so the parser callback rejects it, naming its key path.
class DuplicateKeyCheck {
public:
    explicit DuplicateKeyCheck(const std::string& file) : m_file(file) {}

    bool operator()(int, nlohmann::json::parse_event_t event, const Json& parsed) {
        using Event = nlohmann::json::parse_event_t;
        switch (event) {
            case Event::object_start:
            case Event::array_start:
                count_element();
                m_frames.push_back(Frame{event == Event::array_start, 0, {}, {}});
                break;
            case Event::object_end:
            case Event::array_end:
                if (!m_frames.empty()) m_frames.pop_back();
                break;
            case Event::key: {
                Frame& top = m_frames.back();
                top.key = parsed.get<std::string>();
                if (!top.keys.insert(top.key).second) {
                    throw InputError(m_file + ": " + path() + ": duplicate key");
                }
                break;
            }
            case Event::value:
                count_element();
                break;
        }
        return true;
    }

private:
    struct Frame {
        bool is_array;
        std::size_t count;
        std::string key;
        std::set<std::string> keys;
    };

    void count_element() {
        if (!m_frames.empty() && m_frames.back().is_array) ++m_frames.back().count;
    }

    std::string path() const {
        std::string out;
        for (const Frame& f : m_frames) {
            if (f.is_array) {
                out += "[" + std::to_string(f.count == 0 ? 0 : f.count - 1) + "]";
            } else {
                out += (out.empty() ? "" : ".") + f.key;
            }
        }
        return out;
    }

    std::string m_file;
    std::vector<Frame> m_frames;
};

// The byte offset of the first '[' or '{' that opens level k_max_json_depth + 1, or npos.
// Scanned before parsing, outside strings, so that no later recursion (nlohmann's copies, the
// scene loader's groups) can run out of stack on a hostile file.
std::size_t too_deep_at(const std::string& text) {
    std::size_t depth = 0;
    bool in_string = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (c == '\\') {
                ++i;
            } else if (c == '"') {
                in_string = false;
            }
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > k_max_json_depth) return i;
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        }
    }
    return std::string::npos;
}

}  // namespace

Json parse_json(const std::string& text, const std::string& file) {
    if (const std::size_t at = too_deep_at(text); at != std::string::npos) {
        throw InputError(text_position(file, text, at) +
                         ": arrays and objects nested deeper than " +
                         std::to_string(k_max_json_depth) + " levels");
    }
    try {
        return Json::parse(text, DuplicateKeyCheck(file));
    } catch (const Json::parse_error& e) {
        // nlohmann reports the byte index (1-based) of the last character it read.
        const std::size_t offset = e.byte == 0 ? 0 : e.byte - 1;
        std::string why = json_message(e.what());
        // The message repeats nlohmann's own position: "parse error at line L, column C: ...".
        if (why.rfind("parse error", 0) == 0) {
            if (const std::size_t colon = why.find(": "); colon != std::string::npos) {
                why = why.substr(colon + 2);
            }
        }
        throw InputError(text_position(file, text, offset) + ": " + why);
    } catch (const Json::out_of_range& e) {
        // A number too large for a double ("number overflow parsing '1e999'") carries no byte
        // offset: locate the literal it quotes.
        const std::string why = json_message(e.what());
        const std::size_t open = why.find('\''), close = why.rfind('\'');
        if (open != std::string::npos && close > open) {
            const std::size_t at = text.find(why.substr(open + 1, close - open - 1));
            if (at != std::string::npos) {
                throw InputError(text_position(file, text, at) + ": " + why);
            }
        }
        throw InputError(file + ": " + why);
    }
}

Json read_json_file(const std::filesystem::path& path) {
    return parse_json(read_text_file(path), path.string());
}

void JsonChecker::fail(const std::string& key, const std::string& message) const {
    throw InputError(m_file + ": " + (key.empty() ? "" : key + ": ") + message);
}

void JsonChecker::expect_object(const Json& j, const std::string& key) const {
    if (!j.is_object()) fail(key, "expected an object, got " + type_of(j));
}

void JsonChecker::check_keys(const Json& j, const std::string& key,
                             std::initializer_list<std::string_view> allowed) const {
    expect_object(j, key);
    for (const auto& item : j.items()) {
        if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
            fail(child(key, item.key()), "unknown key (expected one of: " + join(allowed) + ")");
        }
    }
}

double JsonChecker::number(const Json& j, const std::string& key) const {
    if (!j.is_number()) fail(key, "expected a number, got " + type_of(j));
    const double v = j.get<double>();
    if (!std::isfinite(v) || std::abs(v) > std::numeric_limits<float>::max()) {
        fail(key, "number is not finite in single precision");
    }
    return v;
}

int JsonChecker::positive_int(const Json& j, const std::string& key) const {
    if (!j.is_number_integer()) fail(key, "expected a positive integer, got " + type_of(j));
    const auto v = j.get<std::int64_t>();
    if (v <= 0 || v > 1 << 20) fail(key, "must be a positive integer up to 1048576");
    return static_cast<int>(v);
}

Eigen::Vector3d JsonChecker::vec3(const Json& j, const std::string& key) const {
    if (!j.is_array() || j.size() != 3) {
        fail(key, "expected an array of 3 numbers, got " + describe(j));
    }
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a) v[a] = number(j[a], index(key, static_cast<std::size_t>(a)));
    return v;
}

Eigen::Vector3d JsonChecker::point(const Json& j, const std::string& key) const {
    const Eigen::Vector3d v = vec3(j, key);
    for (int a = 0; a < 3; ++a) {
        if (std::abs(v[a]) > k_max_coordinate) {
            char value[32];
            std::snprintf(value, sizeof value, "%g", v[a]);
            fail(index(key, static_cast<std::size_t>(a)),
                 std::string("coordinate ") + value +
                     " is beyond +-1e15, the largest radbake accepts (single-precision ray "
                     "tracing)");
        }
    }
    return v;
}

Rgb JsonChecker::rgb(const Json& j, const std::string& key) const {
    if (j.is_number()) return Rgb::Constant(static_cast<float>(number(j, key)));
    if (!j.is_array() || j.size() != 3) {
        fail(key, "expected a number or an array of 3 numbers, got " + describe(j));
    }
    return vec3(j, key).cast<float>().array();
}

std::string JsonChecker::string(const Json& j, const std::string& key) const {
    if (!j.is_string()) fail(key, "expected a string, got " + type_of(j));
    return j.get<std::string>();
}

std::string JsonChecker::child(const std::string& key, std::string_view name) {
    return key.empty() ? std::string(name) : key + "." + std::string(name);
}

std::string JsonChecker::index(const std::string& key, std::size_t i) {
    return key + "[" + std::to_string(i) + "]";
}

}  // namespace radbake::mesh
