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
// friends; libraries never print, so while a read runs they go to a buffer instead. The mutex
// keeps two concurrent reads from swapping each other's streams.
class CaptureOpenMeshStreams {
public:
    CaptureOpenMeshStreams() : m_lock(mutex()) {
        m_err_connected = omerr().disconnect(std::cerr);
        m_log_connected = omlog().disconnect(std::clog);
        m_out_connected = omout().disconnect(std::cout);
        omerr().connect(m_buffer);
        omlog().connect(m_discard);
        omout().connect(m_discard);
    }
    ~CaptureOpenMeshStreams() {
        omerr().flush();
        omerr().disconnect(m_buffer);
        omlog().disconnect(m_discard);
        omout().disconnect(m_discard);
        if (m_err_connected) omerr().connect(std::cerr);
        if (m_log_connected) omlog().connect(std::clog);
        if (m_out_connected) omout().connect(std::cout);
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
    std::ostringstream m_buffer, m_discard;
    bool m_err_connected = false, m_log_connected = false, m_out_connected = false;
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

struct PlyHeader {
    std::optional<std::size_t> vertex_count, face_count;
    bool ascii = false;
};

// Reads the (always ASCII) PLY header for the element counts OpenMesh does not report.
PlyHeader read_ply_header(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string() + ": cannot open: no such file or not readable");
    std::string line;
    if (!std::getline(in, line) || line.substr(0, 3) != "ply") {
        throw InputError(path.string() + ":1: not a PLY file (no \"ply\" magic line)");
    }
    PlyHeader header;
    int number = 1;
    while (std::getline(in, line)) {
        ++number;
        std::istringstream words(line);
        std::string word, element;
        words >> word;
        if (word == "end_header") return header;
        if (word == "format") {
            std::string format;
            words >> format;
            header.ascii = format == "ascii";
        }
        if (word != "element") continue;
        long long count = -1;
        words >> element >> count;
        if (count < 0) {
            throw InputError(path.string() + ":" + std::to_string(number) +
                             ": malformed element line");
        }
        if (element == "vertex") header.vertex_count = static_cast<std::size_t>(count);
        if (element == "face") header.face_count = static_cast<std::size_t>(count);
    }
    throw InputError(path.string() + ": PLY header has no end_header line");
}

// OpenMesh's ASCII reader stops silently at a word it cannot read as a number and reads on
// misaligned; checking every word of the body first gives the line instead.
void check_ascii_body(const std::filesystem::path& path) {
    LineReader in(path);
    while (in.next() && !(in.tokens().size() == 1 && in.tokens()[0] == "end_header")) {
    }
    while (in.next()) {
        for (const std::string_view word : in.tokens()) in.to_float(word, "value");
    }
}

}  // namespace

PolygonModel read_ply(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw InputError(path.string() + ": cannot open: no such file");
    }
    const PlyHeader header = read_ply_header(path);
    if (!header.vertex_count) throw InputError(path.string() + ": PLY has no vertex element");
    if (header.ascii) check_ascii_body(path);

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
