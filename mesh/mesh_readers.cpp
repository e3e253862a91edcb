#include "mesh/mesh_readers.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <cmath>
#include <fstream>
#include <iostream>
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
};

struct PlyElement {
    std::string name;
    std::size_t count = 0;
    std::vector<PlyProperty> properties;
};

struct PlyHeader {
    std::vector<PlyElement> elements;
    std::optional<std::size_t> vertex_count, face_count;
    bool ascii = false;
};

// Reads the (always ASCII) PLY header: the element layout OpenMesh does not report.
PlyHeader read_ply_header(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string() + ": cannot open: no such file or not readable");
    std::string line;
    if (!std::getline(in, line) || line.substr(0, 3) != "ply") {
        throw InputError(path.string() + ":1: not a PLY file (no \"ply\" magic line)");
    }
    PlyHeader header;
    int number = 1;
    auto fail = [&](const std::string& message) {
        throw InputError(path.string() + ":" + std::to_string(number) + ": " + message);
    };
    while (std::getline(in, line)) {
        ++number;
        std::istringstream words(line);
        std::string word;
        words >> word;
        if (word == "end_header") return header;
        if (word == "format") {
            std::string format;
            words >> format;
            header.ascii = format == "ascii";
        } else if (word == "element") {
            PlyElement element;
            long long count = -1;
            words >> element.name >> count;
            if (count < 0) fail("malformed element line");
            element.count = static_cast<std::size_t>(count);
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
            }
            words >> property.name;
            if (property.name.empty()) fail("malformed property line");
            header.elements.back().properties.push_back(std::move(property));
        }
    }
    throw InputError(path.string() + ": PLY header has no end_header line");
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
    if (header.ascii) check_ascii_body(path, header);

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
