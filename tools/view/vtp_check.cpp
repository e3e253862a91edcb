#include "tools/view/vtp_check.h"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mesh/errors.h"

namespace radbake::tools {

namespace {

// Limits far above any bake and far below what would exhaust memory before the data is checked.
constexpr int k_max_depth = 8;
constexpr std::uint64_t k_max_count = std::uint64_t(1) << 32;
constexpr std::uint64_t k_max_components = 64;
// zlib cannot inflate more than about 1032 bytes from one compressed byte (zlib's FAQ).
constexpr std::uint64_t k_max_zlib_ratio = 1032;

struct Element {
    std::string name;
    std::vector<std::pair<std::string, std::string>> attributes;
    std::string_view text;  // character data before the first child (the inline data)
    std::size_t text_at = 0;
    std::vector<Element> children;
    std::size_t line = 1;

    const std::string* attribute(std::string_view key) const {
        for (const auto& [k, v] : attributes) {
            if (k == key) return &v;
        }
        return nullptr;
    }
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool is_name_char(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.' || c == ':';
}

// The XML of a PolyData file: elements, attributes, character data, comments and one prolog;
// no DOCTYPE, CDATA or entities beyond the five predefined ones. AppendedData's raw bytes are
// cut off before parsing (see check_vtp).
class XmlParser {
public:
    XmlParser(std::string_view text, const std::string& name) : m_s(text), m_name(name) {}

    Element parse_document() {
        skip_space();
        if (m_s.substr(m_i, 5) == "<?xml") {
            const auto end = m_s.find("?>", m_i);
            if (end == std::string_view::npos) fail("unterminated XML declaration");
            advance_to(end + 2);
        }
        skip_misc();
        if (m_i >= m_s.size() || m_s[m_i] != '<') fail("not a VTK XML file");
        Element root = parse_element(0);
        skip_misc();
        if (m_i != m_s.size()) fail("bytes after the VTKFile element");
        return root;
    }

    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(m_name + ":" + std::to_string(m_line) + ": malformed .vtp: " + what);
    }

private:
    void advance_to(std::size_t to) {
        for (; m_i < to; ++m_i) {
            if (m_s[m_i] == '\n') ++m_line;
        }
    }
    void skip_space() {
        while (m_i < m_s.size() && is_space(m_s[m_i])) advance_to(m_i + 1);
    }
    void skip_misc() {
        for (;;) {
            skip_space();
            if (m_s.substr(m_i, 4) != "<!--") return;
            const auto end = m_s.find("-->", m_i + 4);
            if (end == std::string_view::npos) fail("unterminated comment");
            advance_to(end + 3);
        }
    }
    std::string parse_name() {
        const std::size_t start = m_i;
        while (m_i < m_s.size() && is_name_char(m_s[m_i])) ++m_i;
        if (m_i == start) fail("expected a name");
        return std::string(m_s.substr(start, m_i - start));
    }
    std::string parse_value() {
        if (m_i >= m_s.size() || (m_s[m_i] != '"' && m_s[m_i] != '\'')) {
            fail("expected a quoted attribute value");
        }
        const char quote = m_s[m_i++];
        std::string value;
        while (m_i < m_s.size() && m_s[m_i] != quote) {
            const char c = m_s[m_i];
            if (c == '<') fail("'<' in an attribute value");
            if (c == '&') {
                static const std::pair<std::string_view, char> entities[] = {{"&lt;", '<'},
                                                                             {"&gt;", '>'},
                                                                             {"&amp;", '&'},
                                                                             {"&quot;", '"'},
                                                                             {"&apos;", '\''}};
                bool known = false;
                for (const auto& [entity, ch] : entities) {
                    if (m_s.substr(m_i, entity.size()) == entity) {
                        value += ch;
                        m_i += entity.size();
                        known = true;
                        break;
                    }
                }
                if (!known) fail("unsupported entity in an attribute value");
                continue;
            }
            value += c;
            advance_to(m_i + 1);
        }
        if (m_i >= m_s.size()) fail("unterminated attribute value");
        ++m_i;
        return value;
    }

    Element parse_element(int depth) {
        if (depth > k_max_depth) fail("elements nested too deeply");
        Element e;
        e.line = m_line;
        ++m_i;  // '<'
        e.name = parse_name();
        for (;;) {
            const std::size_t before = m_i;
            skip_space();
            if (m_i >= m_s.size()) fail("unterminated <" + e.name + "> tag");
            if (m_s.substr(m_i, 2) == "/>") {
                m_i += 2;
                return e;
            }
            if (m_s[m_i] == '>') {
                ++m_i;
                break;
            }
            if (m_i == before) fail("expected a space between attributes");
            std::string key = parse_name();
            skip_space();
            if (m_i >= m_s.size() || m_s[m_i] != '=') fail("expected '=' after " + key);
            ++m_i;
            skip_space();
            std::string value = parse_value();
            if (e.attribute(key) != nullptr) fail("attribute " + key + " given twice");
            e.attributes.emplace_back(std::move(key), std::move(value));
        }
        bool text_done = false;
        e.text_at = m_i;
        for (;;) {
            const std::size_t start = m_i;
            while (m_i < m_s.size() && m_s[m_i] != '<') {
                const char c = m_s[m_i];
                if (c == '&') fail("entity in character data");
                if (c == '>') fail("'>' in character data");
                advance_to(m_i + 1);
            }
            if (!text_done) {
                e.text = m_s.substr(start, m_i - start);
                text_done = true;
            } else {
                for (std::size_t k = start; k < m_i; ++k) {
                    if (!is_space(m_s[k]))
                        fail("character data after the children of <" + e.name + ">");
                }
            }
            if (m_i >= m_s.size()) fail("<" + e.name + "> is not closed");
            if (m_s.substr(m_i, 4) == "<!--") {
                const auto end = m_s.find("-->", m_i + 4);
                if (end == std::string_view::npos) fail("unterminated comment");
                advance_to(end + 3);
                continue;
            }
            if (m_s.substr(m_i, 2) == "</") {
                m_i += 2;
                if (parse_name() != e.name) fail("</...> does not close <" + e.name + ">");
                skip_space();
                if (m_i >= m_s.size() || m_s[m_i] != '>') fail("unterminated closing tag");
                ++m_i;
                return e;
            }
            if (m_s.substr(m_i, 2) == "<!" || m_s.substr(m_i, 2) == "<?") {
                fail("unsupported XML markup");
            }
            e.children.push_back(parse_element(depth + 1));
        }
    }

    std::string_view m_s;
    const std::string& m_name;
    std::size_t m_i = 0;
    std::size_t m_line = 1;
};

enum class Kind { integer, unsigned_integer, floating, string };

struct ArrayType {
    Kind kind = Kind::floating;
    std::size_t bytes = 4;  // one value; 1 for a string array's bytes
};

std::optional<ArrayType> array_type(std::string_view t) {
    if (t == "Int8") return ArrayType{Kind::integer, 1};
    if (t == "UInt8") return ArrayType{Kind::unsigned_integer, 1};
    if (t == "Int16") return ArrayType{Kind::integer, 2};
    if (t == "UInt16") return ArrayType{Kind::unsigned_integer, 2};
    if (t == "Int32") return ArrayType{Kind::integer, 4};
    if (t == "UInt32") return ArrayType{Kind::unsigned_integer, 4};
    if (t == "Int64") return ArrayType{Kind::integer, 8};
    if (t == "UInt64") return ArrayType{Kind::unsigned_integer, 8};
    if (t == "Float32") return ArrayType{Kind::floating, 4};
    if (t == "Float64") return ArrayType{Kind::floating, 8};
    if (t == "String") return ArrayType{Kind::string, 1};
    return std::nullopt;
}

std::optional<std::uint64_t> parse_count(std::string_view s) {
    if (s.empty() || s.size() > 18) return std::nullopt;
    std::uint64_t v = 0;
    for (const char c : s) {
        if (c < '0' || c > '9') return std::nullopt;
        v = 10 * v + static_cast<std::uint64_t>(c - '0');
    }
    return v;
}

std::uint64_t little_endian(const unsigned char* p, std::size_t n) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= std::uint64_t(p[i]) << (8 * i);
    return v;
}

int base64_value(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
}

std::size_t base64_length(std::uint64_t bytes) { return 4 * ((bytes + 2) / 3); }

// Decodes exactly `bytes` bytes from `text` (4 * ceil(bytes / 3) characters, '=' padded).
std::optional<std::vector<unsigned char>> decode_base64(std::string_view text,
                                                        std::uint64_t bytes) {
    if (text.size() != base64_length(bytes)) return std::nullopt;
    std::vector<unsigned char> out;
    out.reserve(bytes);
    for (std::size_t i = 0; i < text.size(); i += 4) {
        int v[4];
        int pad = 0;
        for (int k = 0; k < 4; ++k) {
            const char c = text[i + k];
            if (c == '=' && i + 4 == text.size() && k >= 2) {
                v[k] = 0;
                ++pad;
            } else {
                if (pad > 0) return std::nullopt;
                v[k] = base64_value(c);
                if (v[k] < 0) return std::nullopt;
            }
        }
        const std::uint32_t triple = (std::uint32_t(v[0]) << 18) | (std::uint32_t(v[1]) << 12) |
                                     (std::uint32_t(v[2]) << 6) | std::uint32_t(v[3]);
        const unsigned char three[3] = {static_cast<unsigned char>(triple >> 16),
                                        static_cast<unsigned char>(triple >> 8),
                                        static_cast<unsigned char>(triple)};
        for (int k = 0; k < 3 - pad; ++k) out.push_back(three[k]);
    }
    if (out.size() != bytes) return std::nullopt;
    return out;
}

// Where a binary array's bytes come from: inline base64 text, or the appended block (raw bytes or
// base64 text) from an offset on.
struct Source {
    std::string_view data;  // from the array's first byte (or character) to the end of the block
    bool base64 = false;
    bool whole = false;  // inline: `data` must be used up exactly
};

class Checker {
public:
    Checker(std::string_view bytes, const std::string& name) : m_bytes(bytes), m_name(name) {}

    void run() {
        // AppendedData's raw bytes are not XML: cut them off at its '_' and keep them aside.
        std::string_view xml = m_bytes;
        const auto appended = m_bytes.find("<AppendedData");
        if (appended != std::string_view::npos) {
            const auto underscore = m_bytes.find('_', appended);
            const auto close = m_bytes.rfind("</AppendedData>");
            if (underscore == std::string_view::npos || close == std::string_view::npos ||
                close < underscore) {
                fail_at(m_bytes, appended, "AppendedData has no '_' and </AppendedData>");
            }
            const auto tag_end = m_bytes.find('>', appended);
            if (tag_end == std::string_view::npos || tag_end > underscore) {
                fail_at(m_bytes, appended, "malformed <AppendedData> tag");
            }
            for (std::size_t k = tag_end + 1; k < underscore; ++k) {
                if (!is_space(m_bytes[k])) fail_at(m_bytes, k, "bytes before AppendedData's '_'");
            }
            m_appended = m_bytes.substr(underscore + 1, close - underscore - 1);
            m_appended_xml =
                std::string(m_bytes.substr(0, underscore)) + std::string(m_bytes.substr(close));
            xml = m_appended_xml;
        }
        for (std::size_t k = 0; k < xml.size(); ++k) {
            const auto c = static_cast<unsigned char>(xml[k]);
            if (c >= 0x80 || (c < 0x20 && !is_space(xml[k]))) {
                fail_at(xml, k, "byte " + std::to_string(c) + " outside the appended data");
            }
        }
        XmlParser parser(xml, m_name);
        const Element root = parser.parse_document();
        check_file(root);
    }

private:
    [[noreturn]] void fail(const Element& e, const std::string& what) const {
        throw InputError(m_name + ":" + std::to_string(e.line) + ": malformed .vtp: <" + e.name +
                         ">: " + what);
    }
    [[noreturn]] void fail_at(std::string_view text, std::size_t at,
                              const std::string& what) const {
        const auto line =
            1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
        throw InputError(m_name + ":" + std::to_string(line) + ": malformed .vtp: " + what);
    }

    std::uint64_t count_attribute(const Element& e, std::string_view key, std::uint64_t fallback,
                                  std::uint64_t limit = k_max_count) const {
        const std::string* s = e.attribute(key);
        if (s == nullptr) return fallback;
        const auto v = parse_count(*s);
        if (!v || *v > limit) {
            fail(e, std::string(key) + "=\"" + *s + "\" is not a count up to " +
                        std::to_string(limit));
        }
        return *v;
    }

    void only(const Element& e, std::initializer_list<std::string_view> names) const {
        for (const Element& c : e.children) {
            if (std::find(names.begin(), names.end(), c.name) == names.end()) {
                fail(c, "unexpected inside <" + e.name + ">");
            }
        }
    }
    void no_text(const Element& e) const {
        for (const char c : e.text) {
            if (!is_space(c)) fail(e, "unexpected character data");
        }
    }
    const Element* single(const Element& e, std::string_view name) const {
        const Element* found = nullptr;
        for (const Element& c : e.children) {
            if (c.name != name) continue;
            if (found != nullptr) fail(c, "more than one inside <" + e.name + ">");
            found = &c;
        }
        return found;
    }

    void check_file(const Element& root) {
        if (root.name != "VTKFile") fail(root, "not a VTKFile element");
        const std::string* type = root.attribute("type");
        if (type == nullptr || *type != "PolyData") fail(root, "type is not PolyData");
        const std::string* version = root.attribute("version");
        static const std::string_view versions[] = {"0.1", "1.0", "2.0", "2.1", "2.2"};
        if (version == nullptr ||
            std::find(std::begin(versions), std::end(versions), *version) == std::end(versions)) {
            fail(root, "unsupported version");
        }
        const std::string* order = root.attribute("byte_order");
        if (order == nullptr || *order != "LittleEndian")
            fail(root, "byte_order is not LittleEndian");
        const std::string* header = root.attribute("header_type");
        if (header == nullptr || *header == "UInt32") {
            m_header_bytes = 4;
        } else if (*header == "UInt64") {
            m_header_bytes = 8;
        } else {
            fail(root, "header_type is neither UInt32 nor UInt64");
        }
        if (const std::string* c = root.attribute("compressor")) {
            if (*c != "vtkZLibDataCompressor") fail(root, "compressor " + *c + " is not zlib");
            m_compressed = true;
        }
        only(root, {"PolyData", "AppendedData"});
        no_text(root);
        const Element* appended = single(root, "AppendedData");
        if (appended != nullptr) {
            if (&root.children.back() != appended) fail(*appended, "is not the last element");
            const std::string* encoding = appended->attribute("encoding");
            if (encoding == nullptr || (*encoding != "raw" && *encoding != "base64")) {
                fail(*appended, "encoding is neither raw nor base64");
            }
            m_appended_base64 = *encoding == "base64";
            if (m_appended_base64) {
                while (!m_appended.empty() && is_space(m_appended.back())) {
                    m_appended.remove_suffix(1);
                }
            }
        }
        m_have_appended = appended != nullptr;
        const Element* poly = single(root, "PolyData");
        if (poly == nullptr) fail(root, "no PolyData element");
        only(*poly, {"FieldData", "Piece"});
        no_text(*poly);
        if (const Element* field = single(*poly, "FieldData")) check_field_data(*field);
        const Element* piece = single(*poly, "Piece");
        if (piece == nullptr) fail(*poly, "no Piece element");
        check_piece(*piece);
    }

    void check_field_data(const Element& field) {
        only(field, {"Array", "DataArray"});
        no_text(field);
        for (const Element& a : field.children) {
            const std::uint64_t tuples = count_attribute(a, "NumberOfTuples", 0);
            decode(a, tuples);
        }
    }

    void check_piece(const Element& piece) {
        only(piece, {"PointData", "CellData", "Points", "Verts", "Lines", "Strips", "Polys"});
        no_text(piece);
        m_points = count_attribute(piece, "NumberOfPoints", 0);
        std::uint64_t cells = 0;
        for (const char* kind : {"Verts", "Lines", "Strips", "Polys"}) {
            const std::uint64_t n = count_attribute(piece, std::string("NumberOf") + kind, 0);
            cells += n;
            check_cells(piece, kind, n);
        }
        const Element* points = single(piece, "Points");
        if (points == nullptr) fail(piece, "no Points element");
        only(*points, {"DataArray"});
        no_text(*points);
        if (points->children.size() != 1) fail(*points, "needs exactly one DataArray");
        const Array p = decode(points->children[0], m_points);
        if (p.type.kind != Kind::floating || p.components != 3) {
            fail(points->children[0], "points are not 3-component Float32 or Float64");
        }
        for (std::uint64_t i = 0; i < p.values.size(); ++i) {
            if (!std::isfinite(p.values[i])) {
                fail(points->children[0], "point " + std::to_string(i / 3) + " is not finite");
            }
        }
        for (const char* kind : {"PointData", "CellData"}) {
            const Element* data = single(piece, kind);
            if (data == nullptr) continue;
            only(*data, {"DataArray", "Array"});
            no_text(*data);
            const bool on_cells = std::string_view(kind) == "CellData";
            for (const Element& a : data->children) {
                const Array array = decode(a, on_cells ? cells : m_points);
                const std::string* n = a.attribute("Name");
                if (on_cells && n != nullptr && *n == "radiance") {
                    if (array.type.kind != Kind::floating || array.components != 3) {
                        fail(a, "radiance is not a 3-component Float32 or Float64 array");
                    }
                    m_radiance = true;
                }
            }
        }
        if (!m_radiance) {
            fail(piece, "no cell array \"radiance\" (3 components), as radbake's bakes have");
        }
    }

    void check_cells(const Element& piece, const char* kind, std::uint64_t n) {
        const Element* e = single(piece, kind);
        if (e == nullptr) {
            if (n > 0) fail(piece, std::string("declares ") + kind + " but has no <" + kind + ">");
            return;
        }
        only(*e, {"DataArray"});
        no_text(*e);
        const Element *connectivity = nullptr, *offsets = nullptr;
        for (const Element& a : e->children) {
            const std::string* name = a.attribute("Name");
            const Element** slot = name == nullptr           ? nullptr
                                   : *name == "connectivity" ? &connectivity
                                   : *name == "offsets"      ? &offsets
                                                             : nullptr;
            if (slot == nullptr) fail(a, "neither connectivity nor offsets");
            if (*slot != nullptr) fail(a, "given twice");
            *slot = &a;
        }
        if (connectivity == nullptr || offsets == nullptr) {
            fail(*e, "needs a connectivity and an offsets array");
        }
        const Array c = decode(*connectivity, std::nullopt);
        const Array o = decode(*offsets, n);
        for (const Array* a : {&c, &o}) {
            if (a->type.kind == Kind::floating || a->type.kind == Kind::string ||
                a->components != 1) {
                fail(a == &c ? *connectivity : *offsets, "is not a 1-component integer array");
            }
        }
        for (std::size_t i = 0; i < c.values.size(); ++i) {
            if (c.values[i] < 0 || c.values[i] >= static_cast<double>(m_points)) {
                fail(*connectivity, "point index " + std::to_string(std::int64_t(c.values[i])) +
                                        " of entry " + std::to_string(i) + " is not below " +
                                        "NumberOfPoints " + std::to_string(m_points));
            }
        }
        const double smallest = std::string_view(kind) == "Verts"   ? 1
                                : std::string_view(kind) == "Lines" ? 2
                                                                    : 3;
        double previous = 0;
        for (std::size_t i = 0; i < o.values.size(); ++i) {
            if (o.values[i] - previous < smallest) {
                fail(*offsets, "cell " + std::to_string(i) + " has fewer than " +
                                   std::to_string(int(smallest)) + " points");
            }
            previous = o.values[i];
        }
        if (previous != static_cast<double>(c.values.size())) {
            fail(*offsets, "the last offset is not the connectivity's size " +
                               std::to_string(c.values.size()));
        }
    }

    struct Array {
        ArrayType type;
        std::uint64_t components = 1;
        std::vector<double> values;  // numeric arrays
    };

    // Checks one DataArray (or FieldData Array) against the tuple count it must have
    // (std::nullopt: any whole number of tuples) and returns its values.
    Array decode(const Element& a, std::optional<std::uint64_t> tuples) {
        only(a, {"InformationKey"});
        for (const Element& key : a.children) {
            only(key, {"Value"});
            no_text(key);
            for (const Element& v : key.children) only(v, {});
        }
        Array out;
        const std::string* type = a.attribute("type");
        const auto t = type == nullptr ? std::nullopt : array_type(*type);
        if (!t) fail(a, "unsupported type");
        out.type = *t;
        out.components = count_attribute(a, "NumberOfComponents", 1, k_max_components);
        if (out.components == 0) fail(a, "NumberOfComponents is 0");
        if (a.attribute("NumberOfTuples") != nullptr) {
            const std::uint64_t declared = count_attribute(a, "NumberOfTuples", 0);
            if (tuples && declared != *tuples) {
                fail(a, "NumberOfTuples " + std::to_string(declared) + " is not the piece's " +
                            std::to_string(*tuples));
            }
            tuples = declared;
        }
        const std::string* format = a.attribute("format");
        if (format == nullptr) fail(a, "no format");
        if (*format == "ascii") {
            decode_ascii(a, tuples, out);
        } else if (*format == "binary") {
            decode_bytes(a, Source{trimmed(a.text), true, true}, tuples, out);
        } else if (*format == "appended") {
            if (!m_have_appended) fail(a, "format appended without AppendedData");
            const std::uint64_t offset =
                count_attribute(a, "offset", std::numeric_limits<std::uint64_t>::max(),
                                std::numeric_limits<std::uint32_t>::max());
            if (offset > m_appended.size()) fail(a, "offset beyond the appended data");
            no_text(a);
            decode_bytes(a, Source{m_appended.substr(offset), m_appended_base64, false}, tuples,
                         out);
        } else {
            fail(a, "format is none of ascii, binary, appended");
        }
        return out;
    }

    static std::string_view trimmed(std::string_view s) {
        while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
        while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
        return s;
    }

    void check_value_count(const Element& a, std::uint64_t values,
                           std::optional<std::uint64_t> tuples, const Array& out) const {
        if (values % out.components != 0) {
            fail(a, std::to_string(values) + " values are not whole tuples of " +
                        std::to_string(out.components));
        }
        if (tuples && values / out.components != *tuples) {
            fail(a, "holds " + std::to_string(values / out.components) + " tuples, not " +
                        std::to_string(*tuples));
        }
    }

    void decode_ascii(const Element& a, std::optional<std::uint64_t> tuples, Array& out) const {
        std::string_view s = a.text;
        std::uint64_t values = 0, strings = 0;
        while (true) {
            while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
            if (s.empty()) break;
            std::size_t n = 0;
            while (n < s.size() && !is_space(s[n])) ++n;
            const std::string_view token = s.substr(0, n);
            s.remove_prefix(n);
            double v = 0;
            if (out.type.kind == Kind::floating) {
                const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
                const double limit = out.type.bytes == 4 ? std::numeric_limits<float>::max()
                                                         : std::numeric_limits<double>::max();
                if (r.ec != std::errc() || r.ptr != token.data() + token.size() ||
                    !std::isfinite(v) || std::abs(v) > limit) {
                    fail(a, "\"" + std::string(token.substr(0, 32)) + "\" is not a number");
                }
            } else {
                std::int64_t i = 0;
                const auto r = std::from_chars(token.data(), token.data() + token.size(), i);
                if (r.ec != std::errc() || r.ptr != token.data() + token.size()) {
                    fail(a, "\"" + std::string(token.substr(0, 32)) + "\" is not an integer");
                }
                const unsigned bits = 8 * static_cast<unsigned>(out.type.bytes);
                const bool is_signed = out.type.kind == Kind::integer;
                const std::int64_t lo = is_signed
                                            ? (bits == 64 ? std::numeric_limits<std::int64_t>::min()
                                                          : -(std::int64_t(1) << (bits - 1)))
                                            : 0;
                const std::int64_t hi = bits == 64  ? std::numeric_limits<std::int64_t>::max()
                                        : is_signed ? (std::int64_t(1) << (bits - 1)) - 1
                                                    : (std::int64_t(1) << bits) - 1;
                if (i < lo || i > hi) fail(a, std::string(token) + " is out of the type's range");
                if (out.type.kind == Kind::string && i == 0) ++strings;
                v = static_cast<double>(i);
            }
            ++values;
            if (out.type.kind != Kind::string) out.values.push_back(v);
        }
        if (out.type.kind == Kind::string) {
            check_strings(a, strings, tuples, out);
        } else {
            check_value_count(a, values, tuples, out);
        }
    }

    void check_strings(const Element& a, std::uint64_t strings, std::optional<std::uint64_t> tuples,
                       const Array& out) const {
        if (!tuples) fail(a, "a string array needs NumberOfTuples");
        if (strings < *tuples * out.components) {
            fail(a, "holds " + std::to_string(strings) + " strings, fewer than declared");
        }
    }

    // The first `n` bytes of the stream at the start of `source`, which stays where it is. A
    // base64 stream's first groups decode on their own whatever follows them.
    std::vector<unsigned char> peek(const Element& a, const Source& source, std::uint64_t n) const {
        if (!source.base64) {
            if (n > source.data.size()) fail(a, "data shorter than its header");
            return {source.data.begin(), source.data.begin() + static_cast<std::ptrdiff_t>(n)};
        }
        std::vector<unsigned char> out;
        for (std::size_t i = 0; out.size() < n; i += 4) {
            if (i + 4 > source.data.size()) fail(a, "base64 data shorter than its header");
            auto group = decode_base64(source.data.substr(i, 4), 3);
            if (!group) {
                // A padded group ends the stream.
                for (std::uint64_t k = 1; k <= 2 && !group; ++k) {
                    group = decode_base64(source.data.substr(i, 4), 3 - k);
                }
                if (!group) fail(a, "malformed base64");
                out.insert(out.end(), group->begin(), group->end());
                break;
            }
            out.insert(out.end(), group->begin(), group->end());
        }
        if (out.size() < n) fail(a, "data shorter than its header");
        out.resize(static_cast<std::size_t>(n));
        return out;
    }

    // Consumes one stream of `n` bytes from `source`: raw bytes, or base64 characters encoding
    // exactly those bytes (each of VTK's base64 streams is padded on its own).
    std::vector<unsigned char> take(const Element& a, Source& source, std::uint64_t n) const {
        if (n > source.data.size()) fail(a, "data shorter than it declares");
        if (source.base64) {
            const std::size_t length = base64_length(n);
            if (length > source.data.size()) fail(a, "base64 data shorter than it declares");
            auto decoded = decode_base64(source.data.substr(0, length), n);
            if (!decoded) fail(a, "malformed base64");
            source.data.remove_prefix(length);
            return std::move(*decoded);
        }
        std::vector<unsigned char> out(source.data.begin(),
                                       source.data.begin() + static_cast<std::ptrdiff_t>(n));
        source.data.remove_prefix(static_cast<std::size_t>(n));
        return out;
    }

    void decode_bytes(const Element& a, Source source, std::optional<std::uint64_t> tuples,
                      Array& out) const {
        const std::size_t h = m_header_bytes;
        std::vector<unsigned char> data;
        if (!m_compressed) {
            // One stream: the byte count, then the bytes.
            const std::uint64_t n = little_endian(peek(a, source, h).data(), h);
            if (n > source.data.size()) fail(a, "declares more bytes than the file holds");
            const auto all = take(a, source, h + n);
            data.assign(all.begin() + static_cast<std::ptrdiff_t>(h), all.end());
        } else {
            // The header stream (blocks, block size, last block's size, each block's compressed
            // size), then the compressed blocks in one stream.
            const auto head = peek(a, source, 3 * h);
            const std::uint64_t blocks = little_endian(head.data(), h);
            const std::uint64_t block_size = little_endian(head.data() + h, h);
            const std::uint64_t last_size = little_endian(head.data() + 2 * h, h);
            if (blocks > source.data.size() / h) fail(a, "more blocks than the file holds");
            const auto header = take(a, source, (3 + blocks) * h);
            std::vector<std::uint64_t> sizes(static_cast<std::size_t>(blocks));
            std::uint64_t compressed = 0;
            for (std::size_t b = 0; b < sizes.size(); ++b) {
                sizes[b] = little_endian(header.data() + (3 + b) * h, h);
                if (sizes[b] > source.data.size()) fail(a, "a block is larger than the file");
                compressed += sizes[b];
            }
            if (blocks > 0 && (block_size == 0 || block_size > (std::uint64_t(1) << 30) ||
                               last_size > block_size)) {
                fail(a, "malformed compression header");
            }
            if (blocks == 0 && last_size != 0) fail(a, "malformed compression header");
            const std::uint64_t total =
                blocks == 0 ? 0 : (blocks - 1) * block_size + (last_size ? last_size : block_size);
            if (total > k_max_zlib_ratio * compressed + 64) {
                fail(a, "declares more data than its compressed blocks can hold");
            }
            const auto packed = take(a, source, compressed);
            data.assign(static_cast<std::size_t>(total), 0);
            std::uint64_t in = 0;
            for (std::size_t b = 0; b < sizes.size(); ++b) {
                const std::uint64_t size =
                    b + 1 == sizes.size() && last_size ? last_size : block_size;
                auto length = static_cast<uLongf>(size);
                if (uncompress(data.data() + b * block_size, &length, packed.data() + in,
                               static_cast<uLong>(sizes[b])) != Z_OK ||
                    length != size) {
                    fail(a, "zlib block " + std::to_string(b) + " does not inflate to its size");
                }
                in += sizes[b];
            }
        }
        if (source.whole && !source.data.empty()) fail(a, "bytes after the array's data");
        if (out.type.kind == Kind::string) {
            const auto strings =
                static_cast<std::uint64_t>(std::count(data.begin(), data.end(), 0));
            check_strings(a, strings, tuples, out);
            return;
        }
        if (data.size() % out.type.bytes != 0) fail(a, "data is not whole values");
        const std::uint64_t values = data.size() / out.type.bytes;
        check_value_count(a, values, tuples, out);
        out.values.resize(values);
        for (std::uint64_t i = 0; i < values; ++i) {
            const unsigned char* p = data.data() + i * out.type.bytes;
            const std::uint64_t bits = little_endian(p, out.type.bytes);
            double v = 0;
            if (out.type.kind == Kind::floating) {
                if (out.type.bytes == 4) {
                    float f;
                    const auto b32 = static_cast<std::uint32_t>(bits);
                    std::memcpy(&f, &b32, 4);
                    v = f;
                } else {
                    std::memcpy(&v, &bits, 8);
                }
            } else if (out.type.kind == Kind::integer) {
                const unsigned shift = 64 - 8 * static_cast<unsigned>(out.type.bytes);
                v = static_cast<double>(static_cast<std::int64_t>(bits << shift) >> shift);
            } else {
                v = static_cast<double>(bits);
            }
            out.values[i] = v;
        }
    }

    std::string_view m_bytes;
    const std::string& m_name;
    std::string_view m_appended;
    std::string m_appended_xml;
    bool m_appended_base64 = false;
    bool m_have_appended = false;
    bool m_compressed = false;
    std::size_t m_header_bytes = 4;
    std::uint64_t m_points = 0;
    bool m_radiance = false;
};

}  // namespace

void check_vtp(std::string_view bytes, const std::string& name) {
    if (bytes.empty()) throw InputError(name + ": empty file, not a .vtp");
    Checker(bytes, name).run();
}

}  // namespace radbake::tools
