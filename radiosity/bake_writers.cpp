#include "radiosity/bake_writers.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkErrorCode.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "mesh/fnv1a.h"
#include "mesh/image.h"
#include "radiosity/bake_file.h"
#include "radiosity/bake_folder.h"
#include "radiosity/gltf_writer.h"

namespace radbake::radiosity {
namespace {

template <class Get>
void add_rgb_array(vtkDataSetAttributes* data, const char* name, std::size_t n, Get get) {
    vtkNew<vtkFloatArray> array;
    array->SetName(name);
    array->SetNumberOfComponents(3);
    array->SetNumberOfTuples(static_cast<vtkIdType>(n));
    for (std::size_t i = 0; i < n; ++i) {
        const Rgb v = get(i);
        array->SetTypedTuple(static_cast<vtkIdType>(i), v.data());
    }
    data->AddArray(array);
}

/// Hierarchical bakes: each patch's bisection depth below its input face, and that face.
void add_hierarchy_arrays(const mesh::PatchMesh& mesh, vtkDataSetAttributes* cells) {
    if (mesh.level.size() != mesh.patches.size()) return;
    vtkNew<vtkIntArray> level, input_face;
    level->SetName("level");
    input_face->SetName("input_face");
    for (std::size_t p = 0; p < mesh.patches.size(); ++p) {
        level->InsertNextValue(mesh.level[p]);
        input_face->InsertNextValue(static_cast<int>(mesh.input_face[p]));
    }
    cells->AddArray(level);
    cells->AddArray(input_face);
}

nlohmann::ordered_json rgb_json(const std::array<double, 3>& v) { return {v[0], v[1], v[2]}; }

}  // namespace

void write_vtp(const Bake& bake, const std::filesystem::path& file) {
    const mesh::PatchMesh& mesh = bake.patches;
    const VertexRadiance& v = bake.vertices;
    const std::size_t n = mesh.patches.size();

    vtkNew<vtkPoints> points;
    points->SetDataTypeToFloat();
    points->SetNumberOfPoints(static_cast<vtkIdType>(v.positions.size()));
    for (std::size_t i = 0; i < v.positions.size(); ++i) {
        const Point3& p = v.positions[i];
        points->SetPoint(static_cast<vtkIdType>(i), p.x(), p.y(), p.z());
    }
    vtkNew<vtkCellArray> triangles;
    triangles->AllocateExact(static_cast<vtkIdType>(n), static_cast<vtkIdType>(3 * n));
    for (std::size_t p = 0; p < n; ++p) {
        const vtkIdType ids[3] = {v.corners[p][0], v.corners[p][1], v.corners[p][2]};
        triangles->InsertNextCell(3, ids);
    }
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(points);
    poly->SetPolys(triangles);

    vtkCellData* cells = poly->GetCellData();
    add_rgb_array(cells, "radiosity", n, [&](std::size_t p) { return bake.radiosity[2 * p]; });
    add_rgb_array(cells, "radiosity_back", n,
                  [&](std::size_t p) { return bake.radiosity[2 * p + 1]; });
    add_rgb_array(cells, "radiance", n,
                  [&](std::size_t p) -> Rgb { return bake.radiosity[2 * p] * k_inv_pi; });
    add_rgb_array(cells, "radiance_back", n,
                  [&](std::size_t p) -> Rgb { return bake.radiosity[2 * p + 1] * k_inv_pi; });
    add_rgb_array(cells, "indirect_radiosity", n,
                  [&](std::size_t p) { return bake.indirect[2 * p]; });
    add_rgb_array(cells, "emission", n,
                  [&](std::size_t p) -> Rgb { return mesh.patches[p].emittance * k_inv_pi; });
    add_rgb_array(cells, "reflectance", n,
                  [&](std::size_t p) { return mesh.patches[p].reflectance; });
    vtkNew<vtkFloatArray> area;
    area->SetName("area");
    vtkNew<vtkIntArray> patch_id, material;
    patch_id->SetName("patch_id");
    material->SetName("material");
    for (std::size_t p = 0; p < n; ++p) {
        area->InsertNextValue(mesh.patches[p].area);
        patch_id->InsertNextValue(static_cast<int>(p));
        material->InsertNextValue(static_cast<int>(mesh.patches[p].material));
    }
    cells->AddArray(area);
    cells->AddArray(patch_id);
    cells->AddArray(material);
    add_hierarchy_arrays(mesh, cells);

    vtkPointData* point_data = poly->GetPointData();
    add_rgb_array(point_data, "radiance", v.positions.size(),
                  [&](std::size_t i) { return v.radiance_front[i]; });
    add_rgb_array(point_data, "radiance_back", v.positions.size(),
                  [&](std::size_t i) { return v.radiance_back[i]; });
    add_rgb_array(point_data, "indirect_radiance", v.positions.size(),
                  [&](std::size_t i) { return v.indirect_front[i]; });

    vtkNew<vtkStringArray> names;
    names->SetName("material_names");
    for (const std::string& name : bake.material_names) names->InsertNextValue(name);
    poly->GetFieldData()->AddArray(names);

    // VTK writes into memory and radbake writes the file: VTK 9.1's writer frees its position
    // arrays twice when a write to a full disk fails (a SIGSEGV), and the file's errors are
    // checked by write_file_bytes like every other file's.
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->WriteToOutputStringOn();
    writer->SetInputData(poly);
    writer->SetDataModeToBinary();
    writer->SetCompressorTypeToZLib();
    // VTK prints its errors itself (several lines on stderr); the error code says it all.
    const bool warnings = vtkObject::GetGlobalWarningDisplay();
    vtkObject::GlobalWarningDisplayOff();
    const int written = writer->Write();
    vtkObject::SetGlobalWarningDisplay(warnings);
    const unsigned long code = writer->GetErrorCode();
    if (written != 1 || code != vtkErrorCode::NoError) {
        const char* why = vtkErrorCode::GetStringFromErrorCode(code);
        throw InputError(file.string() + ": cannot write VTK file (" +
                         std::string(why ? why : "unknown error") + ")");
    }
    const std::string bytes = writer->GetOutputString();
    write_atomically(file, [&](const std::filesystem::path& temporary) {
        write_file_bytes(temporary, bytes, file);
    });
}

void write_ply(const Bake& bake, const std::filesystem::path& file) {
    const VertexRadiance& v = bake.vertices;
    std::string out;
    out += "ply\nformat binary_little_endian 1.0\n";
    out +=
        "comment radbake bake: radiance_* is linear front-side radiance in W sr^-1 m^-2, "
        "red/green/blue its sRGB encoding clamped to [0, 1]\n";
    out += "element vertex " + std::to_string(v.positions.size()) + "\n";
    for (const char* p : {"x", "y", "z", "radiance_r", "radiance_g", "radiance_b"}) {
        out += std::string("property float ") + p + "\n";
    }
    out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out += "element face " + std::to_string(v.corners.size()) + "\n";
    out += "property list uchar uint vertex_indices\nend_header\n";
    auto put_u32 = [&](std::uint32_t x) {
        for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((x >> (8 * i)) & 0xff));
    };
    auto put_f32 = [&](float f) {
        std::uint32_t bits;
        std::memcpy(&bits, &f, 4);
        put_u32(bits);
    };
    for (std::size_t i = 0; i < v.positions.size(); ++i) {
        for (int a = 0; a < 3; ++a) put_f32(v.positions[i][a]);
        for (int c = 0; c < 3; ++c) put_f32(v.radiance_front[i][c]);
        for (int c = 0; c < 3; ++c)
            out.push_back(static_cast<char>(srgb_byte(v.radiance_front[i][c])));
    }
    for (const auto& c : v.corners) {
        out.push_back(3);
        for (const std::uint32_t i : c) put_u32(i);
    }
    write_atomically(file, [&](const std::filesystem::path& temporary) {
        write_file_bytes(temporary, out, file);
    });
}

/// What the hierarchical method did, for bake.json.
nlohmann::ordered_json hierarchy_json(const HierarchyStats& h) {
    using json = nlohmann::ordered_json;
    json rounds = json::array();
    for (const RefinementRound& r : h.rounds) {
        rounds.push_back({{"links", r.links},
                          {"elements", r.elements},
                          {"leaves", r.leaves},
                          {"links_evaluated", r.links_evaluated},
                          {"sweeps", r.sweeps},
                          {"residual", r.residual},
                          {"seconds", r.seconds}});
    }
    return {{"error", h.error},
            {"min_edge", h.min_edge},
            {"link_samples", h.link_samples},
            {"cluster_samples", h.cluster_samples},
            {"input_faces", h.input_faces},
            {"elements", h.elements},
            {"leaves", h.leaves},
            {"clusters", h.clusters},
            {"planar_clusters", h.planar_clusters},
            {"curved_clusters", h.curved_clusters},
            {"volume_clusters", h.volume_clusters},
            {"links",
             {{"total", h.links.total()},
              {"cluster_cluster", h.links.cluster_cluster},
              {"cluster_element", h.links.cluster_element},
              {"element_element", h.links.element_element}}},
            {"max_level", h.max_level},
            {"leaves_per_level", h.leaves_per_level},
            {"rays", {{"links", h.link_rays}, {"escape", h.escape_rays}}},
            {"bytes", {{"links", h.link_bytes}, {"nodes", h.node_bytes}}},
            {"bytes_per_link", h.bytes_per_link},
            {"rounds", rounds},
            {"final_gather",
             {{"rays_per_vertex_side", h.gather_rays},
              {"light_samples_per_vertex_side", h.gather_light_samples},
              {"contrast", h.gather_contrast},
              {"passes", h.gather_passes},
              {"leaves_split", h.gather_splits},
              {"vertex_sides", h.gather.vertex_sides},
              {"offset_sides", h.gather.offset_sides},
              {"rays", {{"gather", h.gather.gather_rays}, {"shadow", h.gather.shadow_rays}}}}},
            {"seconds",
             {{"refine", h.refine_seconds},
              {"solve", h.solve_seconds},
              {"final_gather", h.gather.seconds},
              {"escape", h.escape_seconds}}}};
}

void write_bake_json(const Bake& bake, const std::filesystem::path& file) {
    using json = nlohmann::ordered_json;
    const BakeStats& s = bake.stats;
    const BakeOptions& o = s.options;
    const FormFactorStats& ff = s.form_factors;
    json j;
    j["format"] = "radbake bake report";
    j["version"] = 1;
    j["scene"] = {{"path", bake.scene_source.string()}, {"hash", hash_text(bake.scene_hash)}};
    j["method"] = std::string(bake_method_name(s.method));
    j["options"] = {{"patches",
                     {{"max_edge", o.patches.max_edge},
                      {"target_count", o.patches.target_count},
                      {"remesh", o.patches.remesh}}},
                    {"form_factors",
                     {{"rays_per_patch", o.form_factors.rays_per_patch},
                      {"seed", o.form_factors.seed},
                      {"specular_paths", o.form_factors.specular_paths},
                      {"specular_depth", o.form_factors.specular_depth},
                      {"analytic_emitters", o.form_factors.analytic_emitters},
                      {"emitter_receiver_samples", o.form_factors.emitter_receiver_samples},
                      {"emitter_rays_per_patch", o.form_factors.emitter_rays_per_patch}}},
                    {"solver",
                     {{"method", std::string(solver_method_name(o.solver.method))},
                      {"tolerance", o.solver.tolerance},
                      {"max_iterations", o.solver.max_iterations}}},
                    {"crease_angle_degrees", o.crease_angle_degrees}};
    j["patches"] = {{"count", s.patches},
                    {"unknowns", s.unknowns},
                    {"shading_vertices", s.shading_vertices},
                    {"max_edge", s.max_edge},
                    {"diffuse_area", s.diffuse_area}};
    j["repair"] = {{"degenerate_faces_removed", s.repair.degenerate_faces_removed},
                   {"duplicate_vertices_merged", s.repair.duplicate_vertices_merged},
                   {"self_intersections", s.repair.self_intersections},
                   {"remeshed_objects", s.repair.remeshed_objects},
                   {"coplanar",
                    {{"regions", s.repair.coplanar_regions},
                     {"faces_in", s.repair.coplanar_faces_in},
                     {"faces_out", s.repair.coplanar_faces_out}}}};
    const mesh::ContactReport& c = s.repair.contacts;
    j["contacts"] = {{"enabled", c.enabled},
                     {"tolerance", c.tolerance},
                     {"candidate_pairs", c.candidate_pairs},
                     {"contact_pairs", c.contact_pairs},
                     {"near_distance", c.near_distance},
                     {"near_pairs", c.near_pairs},
                     {"faces_split", c.faces_split},
                     {"pieces", c.pieces},
                     {"hidden_faces", c.hidden_faces},
                     {"hidden_area", c.hidden_area},
                     {"coplanar_overlaps", c.coplanar_overlaps},
                     {"coplanar_overlap_area", c.coplanar_overlap_area},
                     {"inside_solid_faces", c.inside_solid_faces}};
    j["form_factors"] = {{"rays_cast", ff.rays_cast},
                         {"rays_lost", ff.rays_lost},
                         {"shadow_rays", ff.shadow_rays},
                         {"specular_rays", ff.specular_rays},
                         {"nonzeros", ff.nonzeros},
                         {"rgb_nonzeros", ff.rgb_nonzeros},
                         {"bytes", ff.bytes},
                         {"specular_energy_fraction", ff.specular_energy_fraction},
                         {"rays_per_patch", ff.rays_per_patch},
                         {"emitter_rays_per_patch", ff.emitter_rays_per_patch},
                         {"emitter_receiver_samples", ff.emitter_receiver_samples},
                         {"emitters", ff.emitters}};
    json history = json::array();
    for (const ResidualSample& r : s.history) {
        history.push_back({{"iteration", r.iteration},
                           {"seconds", r.seconds},
                           {"residual", rgb_json(r.residual)}});
    }
    j["solver"] = {{"method", std::string(solver_method_name(o.solver.method))},
                   {"iterations", s.iterations},
                   {"final_residual", s.final_residual},
                   {"converged", s.converged},
                   {"history", history}};
    std::array<double, 3> imbalance{};
    for (int c = 0; c < 3; ++c) {
        const double e = s.energy.emitted[c] + s.energy.sky_received[c];
        imbalance[c] = e > 0 ? (e - s.energy.absorbed[c] - s.energy.escaped[c]) / e : 0.0;
    }
    j["energy"] = {{"emitted", rgb_json(s.energy.emitted)},
                   {"sky_received", rgb_json(s.energy.sky_received)},
                   {"absorbed", rgb_json(s.energy.absorbed)},
                   {"escaped", rgb_json(s.energy.escaped)},
                   {"escaped_rays", rgb_json(s.energy.escaped_rays)},
                   {"relative_imbalance", rgb_json(imbalance)}};
    if (s.method == BakeMethod::hierarchical) j["hierarchy"] = hierarchy_json(s.hierarchy);
    if (s.method == BakeMethod::flat && o.contrast > 0) {
        j["contrast"] = {{"threshold", o.contrast},
                         {"first_pass_patches", s.contrast.first_pass_patches},
                         {"over_threshold", s.contrast.over_threshold},
                         {"refined", s.contrast.marked}};
    }
    j["seconds"] = {{"patching", s.seconds.patching},
                    {"form_factors", s.seconds.form_factors},
                    {"solve", s.seconds.solve},
                    {"vertex_radiance", s.seconds.vertex_radiance},
                    {"total", s.seconds.total}};
    const std::string text = j.dump(2) + "\n";
    write_atomically(file, [&](const std::filesystem::path& temporary) {
        write_file_bytes(temporary, text, file);
    });
}

void write_bake(const Bake& bake, const std::filesystem::path& dir, const BakeEventFn& event) {
    // bake.bin last: it is what render reads, so a partial commit (never visible to readers,
    // see bake_folder.h) would at least keep the renderer's file of one bake.
    commit_bake_files(dir,
                      {{"radiosity.vtp", [&](const auto& f) { write_vtp(bake, f); }},
                       {"baked.ply", [&](const auto& f) { write_ply(bake, f); }},
                       {"baked.glb", [&](const auto& f) { write_gltf(bake, f); }},
                       {"bake.json", [&](const auto& f) { write_bake_json(bake, f); }},
                       {"bake.bin", [&](const auto& f) { write_bake_file(bake, f); }}},
                      event);
}

}  // namespace radbake::radiosity
