#include "mesh/mesh_readers.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>

#include "mesh/errors.h"
#include "mesh/line_reader.h"

namespace radbake::mesh {
namespace {

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

// OpenMesh reports through its global omerr/omlog/omout streams, which print to std::cerr and
// friends; libraries never print. While a read runs, omlog and omout are switched off and omerr
// goes to a buffer, so its first line can explain a failed read. (OpenMesh's disconnect() does
// not free the target record it made in connect(): two small records per PLY read.) The mutex
// keeps two concurrent reads from swapping each other's streams.
class CaptureOpenMeshStreams {
public:
    CaptureOpenMeshStreams() : m_lock(mutex()) {
        m_log_enabled = omlog().is_enabled();
        m_out_enabled = omout().is_enabled();
        omlog().disable();
        omout().disable();
        m_err_connected = omerr().disconnect(std::cerr);
        omerr().connect(m_buffer);
    }
    ~CaptureOpenMeshStreams() {
        omerr().flush();
        omerr().disconnect(m_buffer);
        if (m_err_connected) omerr().connect(std::cerr);
        if (m_log_enabled) omlog().enable();
        if (m_out_enabled) omout().enable();
    }
    CaptureOpenMeshStreams(const CaptureOpenMeshStreams&) = delete;
    CaptureOpenMeshStreams& operator=(const CaptureOpenMeshStreams&) = delete;

    /// First line OpenMesh wrote to omerr, or "".
    std::string first_error() {
        omerr().flush();
        std::string text = m_buffer.str();
        const std::size_t start = text.find_first_not_of(" \t\r\n");
        if (start == std::string::npos) return {};
        text = text.substr(start);
        return text.substr(0, text.find_first_of("\r\n"));
    }

private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    std::lock_guard<std::mutex> m_lock;
    std::ostringstream m_buffer;
    bool m_err_connected = false, m_log_enabled = false, m_out_enabled = false;
};

// OpenMesh's PLY reader hands every face to its importer, which refuses faces with an index out of
// range or a repeated corner and splits non-manifold ones off onto copied vertices. radbake wants
// the faces exactly as written (it checks them itself and needs no manifold mesh), so this
// importer records them first; OpenMesh's mesh keeps only the vertex positions.
class RecordingImporter : public OpenMesh::IO::ImporterT<PolyMesh> {
public:
    explicit RecordingImporter(PolyMesh& mesh) : ImporterT<PolyMesh>(mesh) {}

    OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3f& point) override {
        ++m_vertices;
        return ImporterT<PolyMesh>::add_vertex(point);
    }
    OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3d& point) override {
        ++m_vertices;
        return ImporterT<PolyMesh>::add_vertex(point);
    }
    OpenMesh::VertexHandle add_vertex() override {
        ++m_vertices;
        return ImporterT<PolyMesh>::add_vertex();
    }
    OpenMesh::FaceHandle add_face(const VHandles& indices) override {
        std::vector<int> face;
        face.reserve(indices.size());
        for (const auto& vh : indices) face.push_back(vh.idx());
        m_faces.push_back(std::move(face));
        return OpenMesh::FaceHandle();  // the PLY reader skips per-face properties for it
    }

    std::size_t vertices_added() const { return m_vertices; }
    const std::vector<std::vector<int>>& faces() const { return m_faces; }

private:
    std::size_t m_vertices = 0;
    std::vector<std::vector<int>> m_faces;
};

struct PlyProperty {
    std::string name;
    bool is_list = false;
    std::size_t bytes = 0;       ///< binary size of a scalar, or of a list's count
    std::size_t item_bytes = 0;  ///< binary size of a list's items
};

struct PlyElement {
    std::string name;
    std::uint64_t count = 0;
    std::vector<PlyProperty> properties;
};

enum class PlyFormat { ascii, binary_little_endian, binary_big_endian };

struct PlyHeader {
    std::vector<PlyElement> elements;
    std::optional<std::uint64_t> vertex_count, face_count;
    PlyFormat format = PlyFormat::ascii;
    bool ascii = false;
    std::uint64_t body_offset = 0;  ///< byte offset of the first element after end_header
};

// Bytes of a PLY scalar type (PLY's names and the sized aliases), 0 if unknown.
std::size_t ply_type_bytes(const std::string& type) {
    static const std::map<std::string, std::size_t, std::less<>> sizes = {
        {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
        {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
        {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
    const auto it = sizes.find(type);
    return it == sizes.end() ? 0 : it->second;
}

// An element count: decimal digits only (no sign, exponent or NaN), at most 2^63 - 1.
std::optional<std::uint64_t> parse_count(const std::string& token) {
    if (token.empty() || token.size() > 18 ||
        token.find_first_not_of("0123456789") != std::string::npos) {
        return std::nullopt;
    }
    return std::stoull(token);
}

// Reads and checks the (always ASCII) PLY header: the element layout OpenMesh does not report.
// Every count must fit the file's size (each element takes at least one byte per property, in
// ASCII and binary alike), so that OpenMesh never loops or allocates for a count the file
// cannot hold; the format must be one of PLY's three, version 1.0.
PlyHeader read_ply_header(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string() + ": cannot open: no such file or not readable");
    std::string line;
    if (!std::getline(in, line) || (line != "ply" && line != "ply\r")) {
        throw InputError(path.string() + ":1: not a PLY file (no \"ply\" magic line)");
    }
    PlyHeader header;
    bool has_format = false;
    int number = 1;
    auto fail = [&](const std::string& message) {
        throw InputError(path.string() + ":" + std::to_string(number) + ": " + message);
    };
    while (std::getline(in, line)) {
        ++number;
        if (number > 10000) fail("PLY header longer than 10000 lines");
        std::istringstream words(line);
        std::string word;
        words >> word;
        if (word == "end_header") {
            if (!has_format) fail("PLY header has no format line");
            std::error_code ec;
            const std::uint64_t size = std::filesystem::file_size(path, ec);
            const std::streamoff end = in.tellg();  // -1 when end_header ends the file
            header.body_offset = end < 0 ? size : static_cast<std::uint64_t>(end);
            const std::uint64_t body = size > header.body_offset ? size - header.body_offset : 0;
            for (const PlyElement& element : header.elements) {
                if (element.count > 0 && element.properties.empty()) {
                    throw InputError(path.string() + ": PLY element " + element.name + " has " +
                                     std::to_string(element.count) + " entries but no properties");
                }
                // Bytes one element takes at least: a character per value in ASCII, the sizes
                // of its scalars and list counts in binary.
                std::uint64_t least = 0;
                for (const PlyProperty& p : element.properties) {
                    least += header.ascii || p.is_list ? 1 : p.bytes;
                }
                // An element of no properties has no entries (checked above): nothing to hold.
                if (least > 0 && element.count > body / least) {
                    throw InputError(path.string() + ": PLY header declares " +
                                     std::to_string(element.count) + " " + element.name +
                                     " elements, more than the file's " + std::to_string(body) +
                                     " bytes of data can hold");
                }
            }
            return header;
        }
        if (word == "format") {
            std::string format, version;
            words >> format >> version;
            if (format == "ascii") {
                header.format = PlyFormat::ascii;
            } else if (format == "binary_little_endian") {
                header.format = PlyFormat::binary_little_endian;
            } else if (format == "binary_big_endian") {
                header.format = PlyFormat::binary_big_endian;
            } else {
                fail("unknown PLY format " + in_quotes(format) +
                     " (expected ascii, binary_little_endian or binary_big_endian)");
            }
            if (version != "1.0" && version != "1") {
                fail("unsupported PLY version " + in_quotes(version) + " (expected 1.0)");
            }
            header.ascii = header.format == PlyFormat::ascii;
            has_format = true;
        } else if (word == "element") {
            PlyElement element;
            std::string count;
            words >> element.name >> count;
            const std::optional<std::uint64_t> n = parse_count(count);
            if (element.name.empty() || !n) {
                fail(
                    "malformed element line (expected \"element NAME COUNT\", COUNT a whole "
                    "number)");
            }
            element.count = *n;
            if (element.name == "vertex") header.vertex_count = element.count;
            if (element.name == "face") header.face_count = element.count;
            header.elements.push_back(std::move(element));
        } else if (word == "property") {
            if (header.elements.empty()) fail("property before any element");
            PlyProperty property;
            std::string type;
            words >> type;
            if (type == "list") {
                std::string count_type, item_type;
                words >> count_type >> item_type;
                property.is_list = true;
                property.bytes = ply_type_bytes(count_type);
                property.item_bytes = ply_type_bytes(item_type);
                if (property.bytes == 0 || property.item_bytes == 0) {
                    fail("unknown list type " + in_quotes(count_type) + " " + in_quotes(item_type));
                }
                if (count_type == "float" || count_type == "float32" || count_type == "double" ||
                    count_type == "float64") {
                    fail("list count type " + in_quotes(count_type) + " is not an integer type");
                }
            } else {
                property.bytes = ply_type_bytes(type);
                if (property.bytes == 0) fail("unknown property type " + in_quotes(type));
            }
            words >> property.name;
            if (property.name.empty()) fail("malformed property line");
            header.elements.back().properties.push_back(std::move(property));
        } else if (word != "comment" && word != "obj_info" && !word.empty()) {
            fail("unknown PLY header line " + in_quotes(word));
        }
    }
    throw InputError(path.string() + ": PLY header has no end_header line");
}

// Walks a binary body against the header (every list's count read, its items skipped), so that
// OpenMesh never reads past the end on a corrupt count: fails naming the element otherwise.
void check_binary_body(const std::filesystem::path& path, const PlyHeader& header) {
    std::ifstream in(path, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    std::uint64_t at = header.body_offset;
    const bool big = header.format == PlyFormat::binary_big_endian;
    for (const PlyElement& element : header.elements) {
        for (std::uint64_t r = 0; r < element.count; ++r) {
            for (const PlyProperty& p : element.properties) {
                if (bytes.size() - std::min<std::uint64_t>(at, bytes.size()) < p.bytes) {
                    throw InputError(path.string() + ": file ends inside " + element.name + " " +
                                     std::to_string(r) + " of " + std::to_string(element.count));
                }
                std::uint64_t n = 0;
                if (p.is_list) {
                    for (std::size_t b = 0; b < p.bytes; ++b) {
                        const std::size_t k = big ? b : p.bytes - 1 - b;
                        n = (n << 8) | static_cast<unsigned char>(bytes[at + k]);
                    }
                }
                at += p.bytes;
                if (p.is_list) {
                    if (n >
                        (bytes.size() - std::min<std::uint64_t>(at, bytes.size())) / p.item_bytes) {
                        throw InputError(path.string() + ": " + element.name + " " +
                                         std::to_string(r) + ": " + p.name + " declares " +
                                         std::to_string(n) + " values, more than the file holds");
                    }
                    at += n * p.item_bytes;
                }
            }
        }
    }
    if (at != bytes.size()) {
        throw InputError(path.string() + ": " + std::to_string(bytes.size() - at) +
                         " bytes after the last element");
    }
}

// OpenMesh's ASCII reader does not notice a missing or unreadable value: it keeps the previous
// one and reads on misaligned. ASCII PLY writes one element per line, so each line is checked
// against the header first (count of values, finite numbers, face indices in range) and errors
// get their line.
void check_ascii_body(const std::filesystem::path& path, const PlyHeader& header) {
    LineReader in(path);
    while (in.next() && !(in.tokens().size() == 1 && in.tokens()[0] == "end_header")) {
    }
    auto next_record = [&]() {
        while (in.next()) {
            if (!in.tokens().empty()) return true;
        }
        return false;
    };
    const std::size_t vertex_count = header.vertex_count.value_or(0);
    for (const PlyElement& element : header.elements) {
        for (std::size_t r = 0; r < element.count; ++r) {
            if (!next_record()) {
                in.fail("file ends after " + std::to_string(r) + " of " +
                        std::to_string(element.count) + " " + element.name + " elements");
            }
            const auto& t = in.tokens();
            std::size_t at = 0;
            for (const PlyProperty& property : element.properties) {
                if (at >= t.size()) {
                    in.fail(element.name + " " + std::to_string(r) + ": missing value of " +
                            property.name);
                }
                if (!property.is_list) {
                    in.to_float(t[at++], property.name);
                    continue;
                }
                const std::int64_t n = in.to_int(t[at++], property.name + " count");
                if (n < 0 || at + static_cast<std::size_t>(n) > t.size()) {
                    in.fail(element.name + " " + std::to_string(r) + ": " + property.name +
                            " declares " + std::to_string(n) + " values but lists " +
                            std::to_string(t.size() - at));
                }
                const bool indices = element.name == "face" && (property.name == "vertex_indices" ||
                                                                property.name == "vertex_index");
                for (std::int64_t k = 0; k < n; ++k) {
                    if (!indices) {
                        in.to_float(t[at++], property.name);
                        continue;
                    }
                    const std::int64_t index = in.to_int(t[at++], "face index");
                    if (index < 0 || static_cast<std::size_t>(index) >= vertex_count) {
                        in.fail("face index " + std::to_string(index) + " out of range (" +
                                std::to_string(vertex_count) + " vertices)");
                    }
                }
            }
            if (at != t.size()) {
                in.fail(element.name + " " + std::to_string(r) + ": " +
                        std::to_string(t.size() - at) + " values more than the header declares");
            }
        }
    }
    if (next_record()) in.fail("unexpected data after the last element");
}

}  // namespace

PolygonModel read_ply(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw InputError(path.string() + ": cannot open: no such file");
    }
    const PlyHeader header = read_ply_header(path);
    if (!header.vertex_count) throw InputError(path.string() + ": PLY has no vertex element");
    if (header.ascii) {
        check_ascii_body(path, header);
    } else {
        check_binary_body(path, header);
    }

    PolyMesh mesh;
    RecordingImporter importer(mesh);
    {
        CaptureOpenMeshStreams capture;
        OpenMesh::IO::Options options;
        if (!OpenMesh::IO::IOManager().read(path.string(), importer, options)) {
            const std::string why = capture.first_error();
            throw InputError(path.string() + ": OpenMesh cannot read this PLY file" +
                             (why.empty() ? std::string() : " (" + why + ")"));
        }
    }
    const std::size_t vertex_count = *header.vertex_count;
    if (importer.vertices_added() != vertex_count) {
        throw InputError(path.string() + ": read " + std::to_string(importer.vertices_added()) +
                         " vertices, the header declares " + std::to_string(vertex_count));
    }
    if (importer.faces().size() != header.face_count.value_or(0)) {
        throw InputError(path.string() + ": read " + std::to_string(importer.faces().size()) +
                         " faces, the header declares " +
                         std::to_string(header.face_count.value_or(0)));
    }
    PolygonModel model;
    model.path = path;
    model.positions.reserve(vertex_count);
    for (std::size_t v = 0; v < vertex_count; ++v) {
        const auto& p = mesh.point(PolyMesh::VertexHandle(static_cast<int>(v)));
        const Point3 q(p[0], p[1], p[2]);
        if (!q.allFinite()) {
            throw InputError(path.string() + ": vertex " + std::to_string(v) +
                             " has a non-finite coordinate");
        }
        model.positions.push_back(q);
    }
    model.material_names.push_back("");
    model.material_line.push_back(0);
    for (std::size_t f = 0; f < importer.faces().size(); ++f) {
        const std::vector<int>& raw = importer.faces()[f];
        if (raw.size() < 3) {
            throw InputError(path.string() + ": face " + std::to_string(f) + " has " +
                             std::to_string(raw.size()) + " vertices (at least 3 needed)");
        }
        std::vector<std::uint32_t> face;
        for (const int index : raw) {
            if (index < 0 || static_cast<std::size_t>(index) >= vertex_count) {
                throw InputError(path.string() + ": face " + std::to_string(f) + ": face index " +
                                 std::to_string(index) + " out of range (" +
                                 std::to_string(vertex_count) + " vertices)");
            }
            face.push_back(static_cast<std::uint32_t>(index));
        }
        model.faces.push_back(std::move(face));
        model.face_line.push_back(0);
        model.face_slot.push_back(0);
    }
    return model;
}

PolygonModel read_off(const std::filesystem::path& path) {
    LineReader in(path);
    PolygonModel model;
    model.path = path;
    model.material_names.push_back("");
    model.material_line.push_back(0);

    auto next_content = [&]() {
        while (in.next()) {
            if (!in.tokens().empty()) return true;
        }
        return false;
    };
    if (!next_content()) in.fail("empty OFF file");
    std::vector<std::string_view> counts = in.tokens();
    const std::string_view first = counts[0];
    if (first.size() >= 3 && first.substr(first.size() - 3) == "OFF") {
        const std::string_view prefix = first.substr(0, first.size() - 3);
        if (prefix != "" && prefix != "C" && prefix != "N" && prefix != "CN" && prefix != "ST" &&
            prefix != "STC" && prefix != "STN" && prefix != "STCN") {
            in.fail("unsupported OFF variant " + in_quotes(first) + " (3D ASCII OFF only)");
        }
        if (counts.size() >= 2 && counts[1] == "BINARY") in.fail("binary OFF is not supported");
        counts.erase(counts.begin());
        if (counts.empty()) {
            if (!next_content()) in.fail("missing vertex and face counts");
            counts = in.tokens();
        }
    }
    if (counts.size() < 2 || counts.size() > 3) {
        in.fail("expected \"vertices faces [edges]\" counts");
    }
    const std::int64_t vertex_count = in.to_int(counts[0], "vertex count");
    const std::int64_t face_count = in.to_int(counts[1], "face count");
    if (counts.size() == 3) in.to_int(counts[2], "edge count");
    if (vertex_count < 0 || face_count < 0) in.fail("counts must not be negative");

    for (std::int64_t v = 0; v < vertex_count; ++v) {
        if (!next_content()) {
            in.fail("file ends after " + std::to_string(v) + " of " + std::to_string(vertex_count) +
                    " vertices");
        }
        const auto& t = in.tokens();
        if (t.size() < 3) in.fail("vertex needs 3 coordinates");
        Point3 p;
        for (int a = 0; a < 3; ++a) p[a] = in.to_float(t[a], "vertex coordinate");
        for (std::size_t a = 3; a < t.size(); ++a) in.to_float(t[a], "vertex value");
        model.positions.push_back(p);
    }
    for (std::int64_t f = 0; f < face_count; ++f) {
        if (!next_content()) {
            in.fail("file ends after " + std::to_string(f) + " of " + std::to_string(face_count) +
                    " faces");
        }
        const auto& t = in.tokens();
        const std::int64_t n = in.to_int(t[0], "face corner count");
        if (n < 3) in.fail("face needs at least 3 vertices, got " + std::to_string(n));
        if (static_cast<std::int64_t>(t.size()) < 1 + n) {
            in.fail("face declares " + std::to_string(n) + " vertices but lists " +
                    std::to_string(t.size() - 1));
        }
        // After the indices an optional colour: RGB or RGBA, or a colour-map index.
        const std::size_t extra = t.size() - 1 - static_cast<std::size_t>(n);
        if (extra > 4) in.fail("face has " + std::to_string(extra) + " values after its indices");
        std::vector<std::uint32_t> face;
        for (std::int64_t c = 0; c < n; ++c) {
            const std::int64_t index = in.to_int(t[1 + c], "face index");
            if (index < 0 || index >= vertex_count) {
                in.fail("face index " + std::to_string(index) + " out of range (" +
                        std::to_string(vertex_count) + " vertices)");
            }
            face.push_back(static_cast<std::uint32_t>(index));
        }
        for (std::size_t a = 1 + n; a < t.size(); ++a) in.to_float(t[a], "face colour");
        model.faces.push_back(std::move(face));
        model.face_line.push_back(in.line_number());
        model.face_slot.push_back(0);
    }
    if (next_content()) in.fail("unexpected data after the last face");
    return model;
}

}  // namespace radbake::mesh
