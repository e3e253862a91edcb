#include "whitted/whitted_renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "mesh/random.h"
#include "mesh/sampling.h"
#include "radiosity/ray_scene.h"
#include "whitted/bsdf.h"
#include "whitted/camera.h"
#include "whitted/film.h"
#include "whitted/ray_differential.h"
#include "whitted/sampler.h"

namespace radbake::whitted {
namespace {

constexpr int k_tile = 16;
/// Tiles per parallel batch; progress is reported between batches from the calling thread.
constexpr int k_tiles_per_batch = 32;
/// Branches of the glass ray tree whose weight falls below this are dropped: after a few
/// internal reflections (R ~ 0.04 each) they carry no visible radiance.
constexpr float k_min_branch_weight = 1e-4f;
/// Shadow rays stop this fraction of the way short of the light point, so the emitter's own
/// patch (coplanar with the emitting triangle) does not occlude it.
constexpr float k_shadow_t_far = 1.0f - 1e-4f;

enum class SurfaceKind { patch, specular_triangle, specular_sphere };

/// An emitting triangle or sphere of the scene, sampled uniformly by area.
struct Light {
    bool sphere = false;
    Point3 p0 = Point3::Zero(), p1 = Point3::Zero(), p2 = Point3::Zero();
    Point3 center = Point3::Zero();
    float radius = 0;
    Vec3 normal = Vec3::Zero();
    float area = 0;
    Rgb radiance = Rgb::Zero();  ///< L_e (a textured light's mean over its surface)
    const mesh::TextureMap* emission_map = nullptr;
    std::array<Vec2, 3> uv{Vec2::Zero(), Vec2::Zero(), Vec2::Zero()};
};

/// Points of the midpoint rule that averages an emission texture over each emitting triangle.
constexpr int k_light_mean_samples = 4096;

/// rho and L_e where a ray meets a patch: the textures' values there, or the patch's own.
struct PatchShading {
    Rgb reflectance;
    Rgb emitted;  ///< L_e of the front side
    /// rho(texel) / rho(patch) per channel (1 where untextured): scales the baked reflected
    /// radiance to show texture detail (docs/textures.md, "the bake").
    Rgb ratio = Rgb::Ones();
    bool textured = false;
};

/// Which per-hit random streams a shading call draws from: the pixel, its sample index, and a
/// counter of diffuse hits along the sample's ray tree (fixed by the tree, so deterministic).
struct SampleKey {
    std::uint64_t seed;
    std::uint32_t pixel;
    std::uint32_t sample;
    std::uint32_t hit_counter = 0;
};

struct TileCounters {
    std::uint64_t rays = 0, shadow_rays = 0;
};

}  // namespace

struct WhittedRenderer::Impl {
    const mesh::Scene* scene;
    const radiosity::Bake* bake;
    std::vector<Point3> specular_positions;
    std::vector<std::array<std::uint32_t, 3>> specular_triangles;
    std::vector<std::uint32_t> specular_triangle_material;
    std::vector<std::uint32_t> specular_sphere_material;
    std::vector<radiosity::SphereShape> specular_spheres;
    std::uint32_t specular_geom = radiosity::k_no_hit;
    std::unique_ptr<radiosity::RayScene> rays;
    std::vector<Light> lights;
    std::vector<float> light_cdf;  ///< inclusive, last entry 1
    std::vector<float> light_probability;

    Impl(const mesh::Scene& s, const radiosity::Bake& b);

    Point3 hit_position(const radiosity::Hit& hit) const;
    Rgb trace(const radiosity::Ray& ray, const RayDifferential& differential, int depth,
              float weight, bool first_diffuse, bool after_specular, const WhittedOptions& o,
              SampleKey& key, TileCounters& counters) const;
    Rgb shade_patch(const radiosity::Hit& hit, const radiosity::Ray& ray,
                    const RayDifferential& differential, bool first_diffuse, bool after_specular,
                    const WhittedOptions& o, SampleKey& key, TileCounters& counters,
                    int depth) const;
    PatchShading patch_shading(const mesh::Patch& patch, const Point3& x, const Vec3& normal,
                               const RayDifferential& differential, const WhittedOptions& o) const;
    Rgb baked_radiance(std::uint32_t patch, bool front, float u, float v, bool indirect_only,
                       const WhittedOptions& o) const;
    Rgb direct_light(const Point3& x, const Vec3& n, const Rgb& reflectance,
                     const WhittedOptions& o, const SampleKey& key, TileCounters& counters) const;
};

WhittedRenderer::Impl::Impl(const mesh::Scene& s, const radiosity::Bake& b) : scene(&s), bake(&b) {
    // Mirror and dielectric triangles of every mesh go into one triangle set.
    for (const mesh::TriangleMesh& m : s.meshes) {
        for (std::size_t t = 0; t < m.triangles.size(); ++t) {
            const std::uint32_t material = m.face_material[t];
            const mesh::Material& mat = s.materials[material];
            if (mat.type == mesh::MaterialType::diffuse) {
                if (mat.is_emissive()) {
                    Light light;
                    light.p0 = m.positions[m.triangles[t][0]];
                    light.p1 = m.positions[m.triangles[t][1]];
                    light.p2 = m.positions[m.triangles[t][2]];
                    const Vec3 cross = (light.p1 - light.p0).cross(light.p2 - light.p0);
                    light.area = 0.5f * cross.norm();
                    if (!(light.area > 0)) continue;
                    light.normal = cross.normalized();
                    light.radiance = mat.emission;
                    if (mat.emission_map) {
                        light.emission_map = &mat.emission_map;
                        light.uv = m.uvs[t];
                        light.radiance =
                            mat.emission_map.triangle_mean(light.uv, k_light_mean_samples);
                    }
                    lights.push_back(light);
                }
                continue;
            }
            std::array<std::uint32_t, 3> tri;
            for (int k = 0; k < 3; ++k) {
                tri[k] = static_cast<std::uint32_t>(specular_positions.size());
                specular_positions.push_back(m.positions[m.triangles[t][k]]);
            }
            specular_triangles.push_back(tri);
            specular_triangle_material.push_back(material);
        }
    }
    std::vector<radiosity::SphereShape>& spheres = specular_spheres;
    for (const mesh::Sphere& sphere : s.spheres) {
        const mesh::Material& mat = s.materials[sphere.material];
        if (mat.type == mesh::MaterialType::diffuse) {
            // Diffuse spheres are in the bake as tessellated patches; emitters are sampled whole.
            if (mat.is_emissive()) {
                Light light;
                light.sphere = true;
                light.center = sphere.center;
                light.radius = sphere.radius;
                light.area = 4.0f * k_pi * sphere.radius * sphere.radius;
                light.radiance = mat.emission;
                if (mat.emission_map) light.emission_map = &mat.emission_map;
                lights.push_back(light);
            }
            continue;
        }
        spheres.push_back({sphere.center, sphere.radius});
        specular_sphere_material.push_back(sphere.material);
    }
    std::vector<radiosity::TriangleSet> meshes;
    std::vector<std::array<std::uint32_t, 3>> patch_triangles;
    patch_triangles.reserve(b.patches.patches.size());
    for (const mesh::Patch& p : b.patches.patches) patch_triangles.push_back(p.vertices);
    meshes.push_back({b.patches.positions, patch_triangles});
    if (!specular_triangles.empty()) {
        specular_geom = 1;
        meshes.push_back({specular_positions, specular_triangles});
    }
    rays = std::make_unique<radiosity::RayScene>(meshes, spheres);

    double total = 0;
    for (const Light& l : lights) total += static_cast<double>(l.area) * luminance(l.radiance);
    double running = 0;
    for (const Light& l : lights) {
        const double w = static_cast<double>(l.area) * luminance(l.radiance);
        running += w;
        light_cdf.push_back(static_cast<float>(running / total));
        light_probability.push_back(static_cast<float>(w / total));
    }
    if (!light_cdf.empty()) light_cdf.back() = 1.0f;
}

// The hit point from the primitive itself (barycentrics, or the sphere's centre and normal)
// rather than origin + t * direction, whose rounding error grows with t and would defeat
// offset_ray_origin on surfaces near a coordinate plane far from the camera.
Point3 WhittedRenderer::Impl::hit_position(const radiosity::Hit& hit) const {
    auto interpolate = [&](const std::vector<Point3>& positions,
                           const std::array<std::uint32_t, 3>& tri) {
        return Point3((1.0f - hit.u - hit.v) * positions[tri[0]] + hit.u * positions[tri[1]] +
                      hit.v * positions[tri[2]]);
    };
    if (hit.geom_id == 0) {
        return interpolate(bake->patches.positions, bake->patches.patches[hit.prim_id].vertices);
    }
    if (hit.geom_id == specular_geom) {
        return interpolate(specular_positions, specular_triangles[hit.prim_id]);
    }
    const radiosity::SphereShape& sphere = specular_spheres[hit.prim_id];
    return sphere.center + sphere.radius * hit.normal;
}

Rgb WhittedRenderer::Impl::baked_radiance(std::uint32_t patch, bool front, float u, float v,
                                          bool indirect_only, const WhittedOptions& o) const {
    if (o.shading == BakeShading::flat) {
        const std::size_t unknown = 2 * static_cast<std::size_t>(patch) + (front ? 0 : 1);
        const Rgb& b = indirect_only ? bake->indirect[unknown] : bake->radiosity[unknown];
        return b * k_inv_pi;
    }
    const radiosity::VertexRadiance& vr = bake->vertices;
    const std::vector<Rgb>& values = indirect_only ? (front ? vr.indirect_front : vr.indirect_back)
                                                   : (front ? vr.radiance_front : vr.radiance_back);
    const std::array<std::uint32_t, 3>& c = vr.corners[patch];
    return (1.0f - u - v) * values[c[0]] + u * values[c[1]] + v * values[c[2]];
}

Rgb WhittedRenderer::Impl::direct_light(const Point3& x, const Vec3& n, const Rgb& reflectance,
                                        const WhittedOptions& o, const SampleKey& key,
                                        TileCounters& counters) const {
    if (lights.empty()) return Rgb::Zero();
    const Point3 origin = radiosity::offset_ray_origin(x, n);
    const int count = o.light_samples;
    // One Owen-scrambled Sobol' stream per (pixel, diffuse hit): its points over all pixel
    // samples and light samples stratify the light's area (and the choice between emitters).
    const std::uint64_t stream = hash_key(key.seed ^ 0x6c696768ull, key.pixel, key.hit_counter);
    Rgb sum = Rgb::Zero();
    for (int k = 0; k < count; ++k) {
        const Vec2 u =
            scrambled_sobol_2d(key.sample * static_cast<std::uint32_t>(count) + k, stream);
        const auto it = std::upper_bound(light_cdf.begin(), light_cdf.end(), u.x());
        const std::size_t i = std::min<std::size_t>(it - light_cdf.begin(), lights.size() - 1);
        const float lo = i == 0 ? 0.0f : light_cdf[i - 1];
        const float u0 =
            std::clamp((u.x() - lo) / std::max(light_cdf[i] - lo, 1e-30f), 0.0f, 0.99999994f);
        const Light& light = lights[i];
        Point3 y;
        Vec3 ny;
        mesh::UvFootprint at;
        if (light.sphere) {
            ny = sample_uniform_sphere(Vec2(u0, u.y()));
            y = light.center + light.radius * ny;
            if (light.emission_map) at.uv = mesh::sphere_uv(ny);
        } else {
            const std::array<float, 3> b = sample_triangle(Vec2(u0, u.y()));
            y = b[0] * light.p0 + b[1] * light.p1 + b[2] * light.p2;
            ny = light.normal;
            if (light.emission_map)
                at.uv = b[0] * light.uv[0] + b[1] * light.uv[1] + b[2] * light.uv[2];
        }
        const Vec3 d = y - x;
        const float dist2 = d.squaredNorm();
        if (!(dist2 > 0)) continue;
        const Vec3 wi = d / std::sqrt(dist2);
        const float cos_x = wi.dot(n), cos_y = -wi.dot(ny);
        if (cos_x <= 0 || cos_y <= 0) continue;
        radiosity::Ray shadow;
        shadow.origin = origin;
        shadow.direction = y - origin;
        shadow.t_far = k_shadow_t_far;
        ++counters.shadow_rays;
        if (rays->occluded(shadow)) continue;
        // Area sampling: (rho / pi) L_e cos_x cos_y / r^2 / pdf_area, pdf_area = P(i) / A_i.
        const Rgb radiance =
            light.emission_map ? light.emission_map->value(at, o.texture_filter) : light.radiance;
        sum += radiance * (cos_x * cos_y / dist2 * light.area / light_probability[i]);
    }
    return reflectance * k_inv_pi * sum / static_cast<float>(count);
}

PatchShading WhittedRenderer::Impl::patch_shading(const mesh::Patch& patch, const Point3& x,
                                                  const Vec3& normal,
                                                  const RayDifferential& differential,
                                                  const WhittedOptions& o) const {
    PatchShading shading{patch.reflectance, patch.emittance * k_inv_pi};
    const mesh::Material& material = scene->materials[patch.material];
    if (!material.is_textured()) return shading;
    shading.textured = true;
    // The patch's point on its input surface: the source triangle (patches lie in its plane)
    // or the sphere it tessellates. Remeshed patches have no known source and stay flat.
    mesh::UvFootprint footprint;
    const std::optional<OffsetPoints> offsets = offset_points(differential, x, normal);
    if (patch.object < scene->meshes.size()) {
        if (patch.source_face == mesh::k_unknown_source_face) return shading;
        footprint = triangle_footprint(scene->meshes[patch.object], patch.source_face, x, offsets);
    } else {
        const mesh::Sphere& sphere = scene->spheres[patch.object - scene->meshes.size()];
        footprint = sphere_footprint(sphere, x, offsets);
    }
    if (material.reflectance_map) {
        shading.reflectance = material.reflectance_map.value(footprint, o.texture_filter);
        shading.ratio = (patch.reflectance > 0.0f)
                            .select(shading.reflectance / patch.reflectance.max(1e-30f), 0.0f);
    }
    if (material.emission_map) {
        shading.emitted = material.emission_map.value(footprint, o.texture_filter);
    }
    return shading;
}

Rgb WhittedRenderer::Impl::shade_patch(const radiosity::Hit& hit, const radiosity::Ray& ray,
                                       const RayDifferential& differential, bool first_diffuse,
                                       bool after_specular, const WhittedOptions& o, SampleKey& key,
                                       TileCounters& counters, int depth) const {
    const std::uint32_t patch_id = hit.prim_id;
    const mesh::Patch& patch = bake->patches.patches[patch_id];
    const bool front = ray.direction.dot(hit.normal) < 0.0f;
    const Point3 x = hit_position(hit);
    const PatchShading shading = patch_shading(patch, x, hit.normal, differential, o);
    // Baked radiance with texture detail: its reflected part scaled by rho(texel) / rho(patch),
    // the patch's mean emission replaced by the texture's at the point.
    auto detailed = [&](const Rgb& baked) {
        if (!shading.textured) return baked;
        if (!front) return Rgb(baked * shading.ratio);
        const Rgb patch_emitted = patch.emittance * k_inv_pi;
        return Rgb((baked - patch_emitted).max(0.0f) * shading.ratio + shading.emitted);
    };
    if (o.gi == GiMode::baked || (o.gi == GiMode::lightmap && !front)) {
        return detailed(baked_radiance(patch_id, front, hit.u, hit.v, false, o));
    }
    if (o.gi == GiMode::lightmap) {
        return detailed(
            radiosity::lightmap_radiance(*o.lightmap, bake->patches, patch_id, hit.u, hit.v));
    }
    if (!first_diffuse) {
        // A gather ray's hit: the light this surface reflects, from the bake. Emission seen
        // directly is the direct term's; seen through mirrors or glass nothing else counts it.
        Rgb l = detailed(baked_radiance(patch_id, front, hit.u, hit.v, false, o));
        if (front && !after_specular) l = (l - shading.emitted).max(0.0f);
        return l;
    }
    const Vec3 n = front ? Vec3(hit.normal) : Vec3(-hit.normal);
    Rgb l = front ? shading.emitted : Rgb(Rgb::Zero());
    l += direct_light(x, n, shading.reflectance, o, key, counters);
    if (o.gi == GiMode::direct_baked) {
        l += baked_radiance(patch_id, front, hit.u, hit.v, true, o) * shading.ratio;
    } else {
        // Final gather: cosine-weighted directions, so each carries rho * L_reflected.
        const Frame frame = Frame::from_normal(n);
        const std::uint64_t stream = hash_key(key.seed ^ 0x67617468ull, key.pixel, key.hit_counter);
        const Point3 origin = radiosity::offset_ray_origin(x, n);
        Rgb sum = Rgb::Zero();
        const int count = o.gather_samples;
        SampleKey inner = key;
        for (int k = 0; k < count; ++k) {
            const Vec2 u =
                scrambled_sobol_2d(key.sample * static_cast<std::uint32_t>(count) + k, stream);
            radiosity::Ray gather;
            gather.origin = origin;
            gather.direction = frame.to_world(sample_cosine_hemisphere(u));
            sum += trace(gather, RayDifferential{}, depth, 1.0f, false, false, o, inner, counters);
        }
        l += shading.reflectance * sum / static_cast<float>(count);
    }
    ++key.hit_counter;
    return l;
}

Rgb WhittedRenderer::Impl::trace(const radiosity::Ray& ray, const RayDifferential& differential,
                                 int depth, float weight, bool first_diffuse, bool after_specular,
                                 const WhittedOptions& o, SampleKey& key,
                                 TileCounters& counters) const {
    ++counters.rays;
    const radiosity::Hit hit = rays->intersect(ray);
    // A ray that leaves the scene sees the sky; in a gather that is light the bake's direct
    // term does not hold (the sky is part of its indirect light, docs/sky.md).
    if (!hit.valid()) return scene->sky.radiance_from(ray.direction.normalized());
    if (hit.geom_id == 0) {
        return shade_patch(hit, ray, differential, first_diffuse, after_specular, o, key, counters,
                           depth);
    }
    if (depth >= o.max_depth) return Rgb::Zero();
    const std::uint32_t material_id = hit.geom_id == specular_geom
                                          ? specular_triangle_material[hit.prim_id]
                                          : specular_sphere_material[hit.prim_id];
    const mesh::Material& material = scene->materials[material_id];
    const Point3 x = hit_position(hit);
    const Vec3 wo = -ray.direction.normalized();
    const bool front = wo.dot(hit.normal) > 0.0f;
    const Vec3 n = front ? Vec3(hit.normal) : Vec3(-hit.normal);
    radiosity::Ray reflected;
    reflected.origin = radiosity::offset_ray_origin(x, n);
    reflected.direction = reflect(wo, n);
    if (material.type == mesh::MaterialType::mirror) {
        const float w = weight * material.reflectance.maxCoeff();
        if (w < k_min_branch_weight) return Rgb::Zero();
        return material.reflectance * trace(reflected, reflect_differential(differential, x, n),
                                            depth + 1, w, first_diffuse, true, o, key, counters);
    }
    // Smooth dielectric: exterior index 1, interior material.ior; the front side is outside.
    const float eta = front ? material.ior : 1.0f / material.ior;
    const float cos_i = std::clamp(wo.dot(n), 0.0f, 1.0f);
    const float r = o.fresnel == FresnelMode::exact ? fresnel_dielectric(cos_i, eta)
                                                    : fresnel_schlick(cos_i, eta);
    Rgb l = Rgb::Zero();
    if (weight * r >= k_min_branch_weight) {
        l += r * trace(reflected, reflect_differential(differential, x, n), depth + 1, weight * r,
                       first_diffuse, true, o, key, counters);
    }
    const float t = 1.0f - r;
    if (weight * t >= k_min_branch_weight) {
        if (const std::optional<Vec3> refracted = refract(wo, n, eta)) {
            radiosity::Ray transmitted;
            transmitted.origin = radiosity::offset_ray_origin(x, -n);
            transmitted.direction = *refracted;
            l += t * trace(transmitted, refract_differential(differential, x, n, eta), depth + 1,
                           weight * t, first_diffuse, true, o, key, counters);
        }
    }
    return l;
}

void check_bake_matches(const mesh::Scene& scene, const radiosity::Bake& bake,
                        std::string_view bake_name) {
    const std::string message = "bake " + std::string(bake_name) + " was made for another scene";
    if (bake.scene_hash != scene.content_hash()) {
        throw InputError(message + " (scene hash differs; re-run radbake bake)");
    }
    const std::size_t patches = bake.patches.patches.size();
    const radiosity::VertexRadiance& vr = bake.vertices;
    const std::size_t shading_vertices = vr.positions.size();
    if (bake.radiosity.size() != 2 * patches || bake.indirect.size() != 2 * patches ||
        vr.corners.size() != patches || vr.radiance_front.size() != shading_vertices ||
        vr.radiance_back.size() != shading_vertices ||
        vr.indirect_front.size() != shading_vertices ||
        vr.indirect_back.size() != shading_vertices) {
        throw InputError(message + " (patch count differs from its radiosity arrays)");
    }
    const std::size_t objects = scene.meshes.size() + scene.spheres.size();
    for (std::size_t i = 0; i < patches; ++i) {
        const mesh::Patch& p = bake.patches.patches[i];
        bool bad = p.material >= scene.materials.size() || p.object >= objects;
        for (std::uint32_t v : p.vertices) bad = bad || v >= bake.patches.positions.size();
        for (std::uint32_t c : vr.corners[i]) bad = bad || c >= shading_vertices;
        if (!bad && scene.materials[p.material].type != mesh::MaterialType::diffuse) bad = true;
        if (bad) throw InputError(message + " (patch " + std::to_string(i) + " does not fit)");
    }
}

WhittedRenderer::WhittedRenderer(const mesh::Scene& scene, const radiosity::Bake& bake) {
    check_bake_matches(scene, bake, "bake");
    m_impl = std::make_unique<Impl>(scene, bake);
}
int square_strata(int spp) {
    if (spp < 1) return 0;
    const auto n = static_cast<std::int64_t>(std::llround(std::sqrt(static_cast<double>(spp))));
    return n * n == spp ? static_cast<int>(n) : 0;
}

WhittedRenderer::~WhittedRenderer() = default;
WhittedRenderer::WhittedRenderer(WhittedRenderer&&) noexcept = default;
WhittedRenderer& WhittedRenderer::operator=(WhittedRenderer&&) noexcept = default;

Image WhittedRenderer::render(const WhittedOptions& options, const ProgressFn& progress) const {
    return render_with_stats(options, progress).image;
}

WhittedResult WhittedRenderer::render_with_stats(const WhittedOptions& o,
                                                 const ProgressFn& progress) const {
    if (o.samples_per_pixel < 1) throw InputError("--spp must be at least 1");
    if (o.max_depth < 0) throw InputError("--max-depth must be 0 or more");
    if (o.width < 0 || o.height < 0) throw InputError("--width and --height must be positive");
    if (o.light_samples < 1) throw InputError("--light-samples must be at least 1");
    if (o.gather_samples < 1) throw InputError("--gather-samples must be at least 1");
    if (o.gi == GiMode::lightmap && (!o.lightmap || o.lightmap->atlas.patch_chart.size() !=
                                                        m_impl->bake->patches.patches.size()))
        throw InputError("gi mode lightmap needs the bake's lightmap (bake with a lightmap)");
    mesh::Camera camera_record = m_impl->scene->camera;
    if (o.width > 0) camera_record.width = o.width;
    if (o.height > 0) camera_record.height = o.height;
    const Camera camera(camera_record);
    const int w = camera.width(), h = camera.height();
    const int tiles_x = (w + k_tile - 1) / k_tile, tiles_y = (h + k_tile - 1) / k_tile;
    const int tile_count = tiles_x * tiles_y;
    const int spp = o.samples_per_pixel;
    const int strata = square_strata(spp);
    const bool stratified = strata > 0;

    WhittedResult result;
    Film film(w, h, PixelFilter(o.pixel_filter));
    std::vector<TileCounters> counters(static_cast<std::size_t>(tile_count));
    const auto start = std::chrono::steady_clock::now();
    const std::uint64_t total = static_cast<std::uint64_t>(w) * h * spp;
    std::uint64_t done = 0;
    if (progress) progress("whitted", 0, total);
    std::vector<FilmTile> film_tiles;
    for (int batch = 0; batch < tile_count; batch += k_tiles_per_batch) {
        const int batch_end = std::min(tile_count, batch + k_tiles_per_batch);
        film_tiles.clear();
        for (int tile = batch; tile < batch_end; ++tile) {
            const int x0 = (tile % tiles_x) * k_tile, y0 = (tile / tiles_x) * k_tile;
            film_tiles.push_back(
                film.make_tile(x0, y0, std::min(w, x0 + k_tile), std::min(h, y0 + k_tile)));
        }
        tbb::parallel_for(
            tbb::blocked_range<int>(batch, batch_end, 1),
            [&](const tbb::blocked_range<int>& range) {
                radiosity::prepare_thread_for_rays();
                for (int tile = range.begin(); tile != range.end(); ++tile) {
                    TileCounters& c = counters[static_cast<std::size_t>(tile)];
                    FilmTile& film_tile = film_tiles[static_cast<std::size_t>(tile - batch)];
                    const int x0 = (tile % tiles_x) * k_tile, y0 = (tile / tiles_x) * k_tile;
                    for (int y = y0; y < std::min(h, y0 + k_tile); ++y) {
                        for (int x = x0; x < std::min(w, x0 + k_tile); ++x) {
                            const auto pixel = static_cast<std::uint32_t>(y * w + x);
                            // Lens points: a Sobol' stream of the pixel over its samples.
                            const std::uint64_t lens_stream =
                                hash_key(o.seed ^ 0x6c656e73ull, pixel);
                            for (int s = 0; s < spp; ++s) {
                                Rng rng(o.seed, pixel, static_cast<std::uint64_t>(s));
                                float jx = rng.uniform(), jy = rng.uniform();
                                if (stratified) {
                                    jx = (static_cast<float>(s % strata) + jx) / strata;
                                    jy = (static_cast<float>(s / strata) + jy) / strata;
                                }
                                const Vec2 u_lens =
                                    camera.needs_lens_sample()
                                        ? scrambled_sobol_2d(static_cast<std::uint32_t>(s),
                                                             lens_stream)
                                        : Vec2(0.5f, 0.5f);
                                const float px = static_cast<float>(x) + jx;
                                const float py = static_cast<float>(y) + jy;
                                const radiosity::Ray ray = camera.generate_ray(px, py, u_lens);
                                const RayDifferential differential =
                                    camera_differential(camera, px, py, u_lens);
                                SampleKey key{o.seed, pixel, static_cast<std::uint32_t>(s)};
                                film_tile.add_sample(x, y, Vec2(jx, jy),
                                                     m_impl->trace(ray, differential, 0, 1.0f, true,
                                                                   false, o, key, c));
                            }
                        }
                    }
                }
            });
        // Tiles join the film in index order, whatever thread rendered them.
        for (const FilmTile& tile : film_tiles) film.merge(tile);
        for (int tile = batch; tile < batch_end; ++tile) {
            const int tw = std::min(k_tile, w - (tile % tiles_x) * k_tile);
            const int th = std::min(k_tile, h - (tile / tiles_x) * k_tile);
            done += static_cast<std::uint64_t>(tw) * th * spp;
        }
        if (progress) progress("whitted", done, total);
    }
    result.image = film.resolve();
    result.stats.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.stats.camera_rays = total;
    for (const TileCounters& c : counters) {
        result.stats.rays += c.rays;
        result.stats.shadow_rays += c.shadow_rays;
    }
    return result;
}

Image render_whitted(const mesh::Scene& scene, const radiosity::Bake& bake,
                     const WhittedOptions& options, const ProgressFn& progress) {
    return WhittedRenderer(scene, bake).render(options, progress);
}

BakeShading parse_bake_shading(std::string_view name, std::string_view option) {
    if (name == "smooth") return BakeShading::smooth;
    if (name == "flat") return BakeShading::flat;
    throw InputError(std::string(option) + ": unknown shading '" + std::string(name) +
                     "' (smooth or flat)");
}

GiMode parse_gi_mode(std::string_view name, std::string_view option) {
    if (name == "baked") return GiMode::baked;
    if (name == "direct+baked") return GiMode::direct_baked;
    if (name == "gather") return GiMode::gather;
    if (name == "lightmap") return GiMode::lightmap;
    throw InputError(std::string(option) + ": unknown mode '" + std::string(name) +
                     "' (baked, direct+baked, gather or lightmap)");
}

FresnelMode parse_fresnel_mode(std::string_view name, std::string_view option) {
    if (name == "exact") return FresnelMode::exact;
    if (name == "schlick") return FresnelMode::schlick;
    throw InputError(std::string(option) + ": unknown Fresnel '" + std::string(name) +
                     "' (exact or schlick)");
}

}  // namespace radbake::whitted
