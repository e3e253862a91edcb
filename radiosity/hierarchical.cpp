#include "radiosity/hierarchical.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "mesh/errors.h"
#include "mesh/random.h"
#include "mesh/sampling.h"
#include "radiosity/final_gather.h"
#include "radiosity/hierarchy.h"
#include "radiosity/links.h"
#include "radiosity/ray_scene.h"
#include "radiosity/specular_geometry.h"

namespace radbake::radiosity {
namespace {

constexpr std::uint64_t k_stream_escape = 12;
constexpr std::size_t k_default_max_links = std::size_t(64) << 20;
/// Rays of the escaped-power estimate, over all lit leaf sides.
constexpr std::uint64_t k_escape_ray_budget = 1u << 21;

using Clock = std::chrono::steady_clock;

/// Radiosity and irradiance of every node: three slots each (front, back, both sides).
struct Field {
    std::vector<Rgb> radiosity;   ///< B per slot; slot 2 is the mean over both sides
    std::vector<Rgb> gathered;    ///< H gathered through the node's own links, per slot
    std::vector<Rgb> irradiance;  ///< leaves: total H per side (2 per node)

    void resize(std::size_t nodes) {
        radiosity.resize(3 * nodes, Rgb::Zero());
        gathered.resize(3 * nodes, Rgb::Zero());
        irradiance.resize(2 * nodes, Rgb::Zero());
    }
};

/// Push-pull (Hanrahan et al. 1991, section 4): irradiance gathered at a node is pushed to its
/// descendants (per unit area, so equally to both sides for a volume cluster); radiosity is
/// pulled back up as the area-weighted mean of the children.
void push_pull(const Hierarchy& h, std::uint32_t id, const Rgb& down_front, const Rgb& down_back,
               Field& f) {
    const Node& n = h.node(id);
    const Rgb both = f.gathered[3 * id + 2];
    const Rgb front = down_front + f.gathered[3 * id] + both;
    const Rgb back = down_back + f.gathered[3 * id + 1] + both;
    Rgb* b = &f.radiosity[3 * id];
    if (n.is_leaf()) {
        b[0] = n.emittance + n.reflectance * front;
        b[1] = n.reflectance * back;
        b[2] = 0.5f * (b[0] + b[1]);
        f.irradiance[2 * id] = front;
        f.irradiance[2 * id + 1] = back;
        return;
    }
    const std::uint32_t c = n.first_child;
    push_pull(h, c, front, back, f);
    push_pull(h, c + 1, front, back, f);
    const float w0 = n.area > 0 ? h.node(c).area / n.area : 0.5f, w1 = 1.0f - w0;
    if (n.planar()) {
        b[0] = w0 * f.radiosity[3 * c] + w1 * f.radiosity[3 * c + 3];
        b[1] = w0 * f.radiosity[3 * c + 1] + w1 * f.radiosity[3 * c + 4];
        b[2] = 0.5f * (b[0] + b[1]);
    } else {
        b[0] = b[1] = b[2] = w0 * f.radiosity[3 * c + 2] + w1 * f.radiosity[3 * c + 5];
    }
}

/// Contact-line marks of a leaf (Patch::contact_edges): its edges that lie along a marked edge
/// of its input face.
std::uint8_t leaf_contact_edges(const std::vector<Point3>& positions, const mesh::Patch& root,
                                const Node& leaf) {
    if (root.contact_edges == 0) return 0;
    std::uint8_t marks = 0;
    for (int e = 0; e < 3; ++e) {
        const Point3& p = positions[leaf.vertices[e]];
        const Point3& q = positions[leaf.vertices[(e + 1) % 3]];
        for (int k = 0; k < 3; ++k) {
            if (!((root.contact_edges >> k) & 1)) continue;
            const Point3& a = positions[root.vertices[k]];
            const Vec3 ab = positions[root.vertices[(k + 1) % 3]] - a;
            const float len2 = ab.squaredNorm();
            auto on_edge = [&](const Point3& x) {
                const float t = (x - a).dot(ab) / len2;
                return t > -1e-5f && t < 1 + 1e-5f &&
                       (x - a - t * ab).squaredNorm() <= 1e-10f * len2;
            };
            if (len2 > 0 && on_edge(p) && on_edge(q)) marks |= std::uint8_t(1u << e);
        }
    }
    return marks;
}

LinkCounts count_links(const Hierarchy& h, const std::vector<Link>& links) {
    LinkCounts c;
    for (const Link& l : links) {
        const int elements =
            (h.node(l.a).kind == NodeKind::element) + (h.node(l.b).kind == NodeKind::element);
        if (elements == 2) {
            ++c.element_element;
        } else if (elements == 1) {
            ++c.cluster_element;
        } else {
            ++c.cluster_cluster;
        }
    }
    return c;
}

class Solver {
public:
    Solver(const mesh::Scene& scene, const mesh::PatchMesh& faces, const HierarchicalOptions& o,
           const SolverOptions& solver, const ProgressFn& progress)
        : m_scene(scene),
          m_faces(faces),
          m_h(faces),
          m_geometry(scene, faces),
          m_estimator(m_h, m_geometry.rays, o.seed),
          m_options(o),
          m_solver(solver),
          m_progress(progress) {
        const Node& root = m_h.node(m_h.root());
        m_min_edge = o.min_edge > 0 ? o.min_edge : root.longest_edge / 200.0f;
        m_error = o.error > 0 ? o.error : k_default_link_error;
        m_link_samples = o.link_samples > 0 ? o.link_samples : k_default_link_samples;
        m_cluster_samples = o.cluster_samples > 0 ? o.cluster_samples : k_default_cluster_samples;
        m_max_links = o.max_links > 0 ? o.max_links : k_default_max_links;
        // The area of a root element (input faces are cut to 16 minimum sizes first).
        m_root_area = 128.0f * m_min_edge * m_min_edge;
        m_field.resize(m_h.nodes().size());
        for (std::size_t f = 0; f < faces.patches.size(); ++f) {
            m_emitted += (faces.patches[f].emittance * faces.patches[f].area).cast<double>();
            m_area += faces.patches[f].area;
        }
    }

    HierarchicalSolution run() {
        m_start = Clock::now();
        push_pull(m_h, m_h.root(), Rgb::Zero(), Rgb::Zero(), m_field);
        m_average = ambient_average();
        std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
        initial_pairs(pairs);
        std::vector<Link> frontier = evaluate(pairs);
        HierarchyStats& stats = m_stats;
        for (int round = 0; round < m_options.max_rounds; ++round) {
            const auto t = Clock::now();
            RefinementRound r;
            const std::uint64_t evaluated_before = m_evaluated;
            if (round > 0) frontier = std::move(m_links);
            const bool changed = refine(std::move(frontier), round == 0);
            estimate_kept_links();
            stats.refine_seconds += seconds_since(t);
            const auto ts = Clock::now();
            r.sweeps = solve(r.residual);
            stats.solve_seconds += seconds_since(ts);
            r.links = m_links.size();
            r.elements = m_h.element_count();
            r.leaves = count_leaves();
            r.links_evaluated = m_evaluated - evaluated_before;
            r.seconds = seconds_since(m_start);
            stats.rounds.push_back(r);
            m_average = solved_average();
            if (!changed && round > 0) break;
        }
        return finish();
    }

private:
    double ambient_average() const {
        // Before any solve: the emitted power spread over all sides and reflected
        // 1 / (1 - rho) times, the ambient term of Cohen et al. 1988.
        const Node& root = m_h.node(m_h.root());
        const double rho = std::min(0.95, double(luminance(root.reflectance)));
        return luminance(m_emitted.cast<float>()) / (2.0 * m_area) / (1.0 - rho);
    }
    double solved_average() const {
        const Rgb b = m_field.radiosity[3 * m_h.root() + 2];
        return std::max(double(luminance(b)), 1e-30);
    }

    /// The first links: every pair of planar roots (the surface groups of input faces), and
    /// within a curved root the two children of each of its clusters, which pairs each two of
    /// its faces once (at the cluster where they part): the inside of a tessellated bowl or
    /// integrating sphere lights itself. Links never end at volume clusters: one radiosity for
    /// both sides of a set of walls whose fronts all face into a room sends half of the light
    /// it gathers to the backs (measured: the Cornell box 25-40% too dark), so volume clusters
    /// only organise the planar roots.
    void planar_roots(std::uint32_t id, std::vector<std::uint32_t>& out) const {
        const Node& n = m_h.node(id);
        if (n.planar()) {
            out.push_back(id);
            return;
        }
        planar_roots(n.first_child, out);
        planar_roots(n.first_child + 1, out);
    }
    void initial_pairs(std::vector<std::pair<std::uint32_t, std::uint32_t>>& out) const {
        std::vector<std::uint32_t> roots;
        planar_roots(m_h.root(), roots);
        for (std::size_t i = 0; i < roots.size(); ++i) {
            for (std::size_t j = i + 1; j < roots.size(); ++j) out.emplace_back(roots[i], roots[j]);
        }
        std::vector<std::uint32_t> stack;
        for (const std::uint32_t r : roots) {
            if (!m_h.node(r).curved) continue;
            stack.assign(1, r);
            while (!stack.empty()) {
                const Node& n = m_h.node(stack.back());
                stack.pop_back();
                if (n.kind == NodeKind::element) continue;  // clusters always have children
                out.emplace_back(n.first_child, n.first_child + 1);
                stack.push_back(n.first_child + 1);
                stack.push_back(n.first_child);
            }
        }
    }

    /// Evaluates each pair's link in parallel; links that carry nothing (no sample saw the
    /// other node) are dropped.
    std::vector<Link> evaluate(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs,
                               int pass = 0) {
        std::vector<std::vector<Link>> links = evaluate_groups(pairs, pass);
        std::vector<Link> kept;
        kept.reserve(links.size());
        for (const auto& group : links) kept.insert(kept.end(), group.begin(), group.end());
        return kept;
    }

    /// The links of each pair (one per pair of sides), evaluated in parallel.
    /// `dark` (when given) marks pairs whose first estimate saw nothing: they are estimated with
    /// the element link's sample count at most (unbiased still, as the count does not depend on
    /// the samples of this estimate).
    std::vector<std::vector<Link>> evaluate_groups(
        const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs, int pass,
        const std::vector<std::uint8_t>* dark = nullptr) {
        std::vector<std::vector<Link>> links(pairs.size());
        std::vector<std::uint64_t> rays(pairs.size(), 0);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pairs.size(), 16),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              prepare_thread_for_rays();
                              for (std::size_t i = r.begin(); i < r.end(); ++i) {
                                  const auto [a, b] = pairs[i];
                                  const bool elements = m_h.node(a).kind == NodeKind::element &&
                                                        m_h.node(b).kind == NodeKind::element;
                                  int samples = elements ? m_link_samples : m_cluster_samples;
                                  if (dark && (*dark)[i])
                                      samples = std::min(samples, m_link_samples);
                                  links[i] = m_estimator.evaluate(a, b, samples, rays[i], pass);
                              }
                          });
        m_evaluated += pairs.size();
        for (const std::uint64_t r : rays) m_stats.link_rays += r;
        return links;
    }

    /// Estimates every link kept by the last refinement again with independent samples
    /// (LinkEstimator::evaluate, pass 1), keeping the oracle's spreads.
    void estimate_kept_links() {
        std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
        std::vector<std::pair<float, float>> spreads;
        std::vector<std::uint8_t> dark;
        for (std::size_t i = 0; i < m_links.size();) {
            std::size_t j = i + 1;
            while (j < m_links.size() && m_links[j].a == m_links[i].a &&
                   m_links[j].b == m_links[i].b)
                ++j;
            if (!m_links[i].estimated) {
                pairs.emplace_back(m_links[i].a, m_links[i].b);
                float sa = 0, sb = 0;
                bool seen = false;
                for (std::size_t k = i; k < j; ++k) {
                    sa = std::max(sa, m_links[k].spread_a);
                    sb = std::max(sb, m_links[k].spread_b);
                    seen = seen || m_links[k].f_ab > 0;
                }
                spreads.emplace_back(sa, sb);
                dark.push_back(!seen);
            }
            i = j;
        }
        if (pairs.empty()) return;
        const std::vector<std::vector<Link>> fresh = evaluate_groups(pairs, 1, &dark);
        std::vector<Link> out;
        out.reserve(m_links.size());
        std::size_t next = 0;
        for (std::size_t i = 0; i < m_links.size();) {
            std::size_t j = i + 1;
            while (j < m_links.size() && m_links[j].a == m_links[i].a &&
                   m_links[j].b == m_links[i].b)
                ++j;
            if (m_links[i].estimated) {
                out.insert(out.end(), m_links.begin() + long(i), m_links.begin() + long(j));
            } else {
                for (Link l : fresh[next]) {
                    // The oracle's spreads stay with the link, oriented as it was.
                    const bool same = l.a == m_links[i].a;
                    l.a = m_links[i].a;
                    l.b = m_links[i].b;
                    if (!same) {
                        l.f_ab = l.f_ab * m_h.side_area(l.b) / m_h.side_area(l.a);
                        std::swap(l.side_a, l.side_b);
                    }
                    l.spread_a = spreads[next].first;
                    l.spread_b = spreads[next].second;
                    l.estimated = true;
                    out.push_back(l);
                }
                ++next;
            }
            i = j;
        }
        m_links = std::move(out);
    }

    /// The planar cluster end of an element-cluster link when the element is nearer to the
    /// cluster's bounding box than the spacing of the cluster's sample points, else k_no_node.
    std::uint32_t near_cluster(const Link& l) const {
        const Node &na = m_h.node(l.a), &nb = m_h.node(l.b);
        if ((na.kind == NodeKind::element) == (nb.kind == NodeKind::element)) return k_no_node;
        const std::uint32_t c = na.kind == NodeKind::element ? l.b : l.a;
        const Node& cluster = m_h.node(c);
        const Node& element = m_h.node(c == l.a ? l.b : l.a);
        const Vec3 outside =
            ((element.center - cluster.center).cwiseAbs() - cluster.half_extent).cwiseMax(0.0f);
        const float gap = outside.norm() - 0.5f * element.longest_edge;
        const float spacing = std::sqrt(cluster.area / float(m_cluster_samples));
        return gap < spacing ? c : k_no_node;
    }

    /// The node to split for a link, or k_no_node to keep it (BF refinement, Hanrahan et al.
    /// 1991, with the spread of the coefficient in place of its value).
    std::uint32_t node_to_split(const Link& l) const {
        const float threshold = static_cast<float>(m_error * m_average);
        const Rgb& ba = m_field.radiosity[3 * l.a + l.side_a];
        const Rgb& bb = m_field.radiosity[3 * l.b + l.side_b];
        // Weighted by sqrt(area / root area), the share of a squared (image) error an element
        // of that size carries, so that corners are not refined to the last element.
        const float wa = std::sqrt(m_h.node(l.a).area / m_root_area);
        const float wb = std::sqrt(m_h.node(l.b).area / m_root_area);
        const float err_a = luminance(m_h.node(l.a).reflectance) * luminance(bb) * l.spread_a * wa;
        const float err_b = luminance(m_h.node(l.b).reflectance) * luminance(ba) * l.spread_b * wb;
        // Two clusters exchange through the point-pair estimator, which is biased when they are
        // close (its kernel is kept finite): such links are refined until they are far apart
        // for their size or one end is an element (exact point-to-triangle factors). A link
        // between two dark sides carries nothing, so its bias does not matter until a solve
        // lights one of them, and a later round refines it then: the parts of a tessellated
        // sphere's dark inside stay a few cluster links (measured on a 1,280-face sphere in the
        // Cornell box: 194 k links evaluated instead of 381 k, the same picture).
        const Node &na = m_h.node(l.a), &nb = m_h.node(l.b);
        const bool near_clusters =
            na.kind != NodeKind::element && nb.kind != NodeKind::element &&
            (na.center - nb.center).norm() < na.longest_edge + nb.longest_edge &&
            (ba.maxCoeff() > 0.0f || bb.maxCoeff() > 0.0f);
        // A planar cluster that an element lies within one of its sample spacings of is split
        // until the link is between elements: its sample points are too sparse to find the
        // peak of the exchange near the element, whose coefficient, carried over by
        // reciprocity, is amplified by A_cluster / A_element (measured: leaves of a block's foot
        // and of a sphere resting on a floor gathering 1.5 to 60 times the floor's radiosity).
        if (const std::uint32_t c = near_cluster(l); c != k_no_node && m_h.can_split(c, 0.0f))
            return c;
        const bool refine_a = err_a > threshold || near_clusters;
        const bool refine_b = err_b > threshold || near_clusters;
        if (!refine_a && !refine_b) return k_no_node;
        const bool a_larger = m_h.side_area(l.a) >= m_h.side_area(l.b);
        std::uint32_t first =
            refine_a && refine_b ? (a_larger ? l.a : l.b) : (refine_a ? l.a : l.b);
        const std::uint32_t second = first == l.a ? l.b : l.a;
        if (m_h.can_split(first, m_min_edge)) return first;
        if (m_h.can_split(second, m_min_edge)) return second;
        return k_no_node;
    }

    /// Refines until every link passes the oracle (or the link budget is spent); true when
    /// anything was split.
    bool refine(std::vector<Link> frontier, bool first_round) {
        bool changed = first_round;
        std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
        std::uint64_t pending_done = 0;
        m_links.clear();
        while (!frontier.empty()) {
            pairs.clear();
            // The links of one node pair (one per pair of sides) are consecutive and refined
            // together: splitting one of them re-estimates them all.
            for (std::size_t i = 0; i < frontier.size();) {
                std::size_t j = i + 1;
                while (j < frontier.size() && frontier[j].a == frontier[i].a &&
                       frontier[j].b == frontier[i].b)
                    ++j;
                std::uint32_t x = k_no_node;
                if (m_links.size() + frontier.size() + pairs.size() < m_max_links &&
                    !over_budget(frontier.size() + pairs.size())) {
                    for (std::size_t k = i; k < j && x == k_no_node; ++k)
                        x = node_to_split(frontier[k]);
                }
                if (x == k_no_node) {
                    m_links.insert(m_links.end(), frontier.begin() + long(i),
                                   frontier.begin() + long(j));
                    i = j;
                    continue;
                }
                const Link& l = frontier[i];
                split(x);
                const std::uint32_t other = x == l.a ? l.b : l.a;
                const std::uint32_t c = m_h.node(x).first_child;
                pairs.emplace_back(c, other);
                pairs.emplace_back(c + 1, other);
                i = j;
            }
            if (pairs.empty()) break;
            changed = true;
            frontier = evaluate(pairs);
            pending_done += pairs.size();
            if (m_progress) m_progress("refine", pending_done, pending_done + frontier.size());
        }
        if (m_progress) m_progress("refine", 1, 1);
        return changed;
    }

    /// Whether the nodes and links (with `pending` links still to place) take more than the
    /// memory bound. Per node: the node, its field and its share of the gathered vertices; per
    /// link: the link and the transient pair and group that evaluate it.
    static constexpr std::uint64_t k_node_bytes = sizeof(Node) + 8 * sizeof(Rgb) + 160;
    static constexpr std::uint64_t k_link_bytes = sizeof(Link) + 64;
    std::uint64_t bytes_in_use(std::size_t pending) const {
        return std::uint64_t(m_h.nodes().size()) * k_node_bytes +
               std::uint64_t(m_links.size() + pending) * k_link_bytes;
    }
    bool over_budget(std::size_t pending = 0) {
        if (m_options.max_bytes == 0 || bytes_in_use(pending) <= m_options.max_bytes) return false;
        m_stats.memory_limit_reached = true;
        return true;
    }
    /// Leaf splits (two nodes each) that still fit the memory bound.
    std::size_t splits_within_budget() const {
        if (m_options.max_bytes == 0) return std::numeric_limits<std::size_t>::max();
        const std::uint64_t used = bytes_in_use(0);
        if (used >= m_options.max_bytes) return 0;
        return static_cast<std::size_t>((m_options.max_bytes - used) / (2 * k_node_bytes));
    }

    void split(std::uint32_t id) {
        if (m_h.node(id).is_leaf()) {
            m_h.split(id);
            m_field.resize(m_h.nodes().size());
            const std::uint32_t c = m_h.node(id).first_child;
            for (std::uint32_t k = c; k < c + 2; ++k) {
                for (int s = 0; s < 3; ++s)
                    m_field.radiosity[3 * k + s] = m_field.radiosity[3 * id + s];
            }
        }
    }

    /// Jacobi sweeps of gather and push-pull until the relative residual (the area-weighted
    /// change of leaf radiosity over the emitted power) is within the tolerance.
    int solve(double& residual) {
        const std::size_t n = m_h.nodes().size();
        std::vector<Rgb> before(2 * n);
        int sweeps = 0;
        const Eigen::Array3d emitted = m_emitted.max(1e-30);
        for (; sweeps < m_solver.max_iterations;) {
            for (std::size_t i = 0; i < n; ++i) {
                before[2 * i] = m_field.radiosity[3 * i];
                before[2 * i + 1] = m_field.radiosity[3 * i + 1];
            }
            gather(m_field.radiosity, m_field.gathered);
            push_pull(m_h, m_h.root(), Rgb::Zero(), Rgb::Zero(), m_field);
            ++sweeps;
            Eigen::Array3d change = Eigen::Array3d::Zero();
            for (std::size_t i = 0; i < n; ++i) {
                const Node& node = m_h.node(static_cast<std::uint32_t>(i));
                if (node.kind != NodeKind::element || !node.is_leaf()) continue;
                const Rgb d = (m_field.radiosity[3 * i] - before[2 * i]).abs() +
                              (m_field.radiosity[3 * i + 1] - before[2 * i + 1]).abs();
                change += double(node.area) * d.cast<double>();
            }
            const Eigen::Array3d r = change / emitted;
            residual = r.maxCoeff();
            m_history.push_back({++m_total_sweeps, seconds_since(m_start), {r[0], r[1], r[2]}});
            if (m_progress) m_progress("gather", 1, 1);
            if (residual <= m_solver.tolerance) break;
        }
        return sweeps;
    }

    /// H of every node from its links: each link adds to both of its ends.
    void gather(const std::vector<Rgb>& radiosity, std::vector<Rgb>& gathered) const {
        std::fill(gathered.begin(), gathered.end(), Rgb::Zero());
        for (const Link& l : m_links) {
            const float f_ba = l.f_ab * m_h.side_area(l.a) / m_h.side_area(l.b);
            gathered[3 * l.a + l.side_a] += l.f_ab * radiosity[3 * l.b + l.side_b];
            gathered[3 * l.b + l.side_b] += f_ba * radiosity[3 * l.a + l.side_a];
        }
    }

    std::size_t count_leaves() const {
        std::size_t c = 0;
        for (const Node& n : m_h.nodes()) c += n.kind == NodeKind::element && n.is_leaf();
        return c;
    }

    /// Leaves of every input face's tree, depth first in face order.
    std::vector<std::uint32_t> leaves() const {
        std::vector<std::uint32_t> out, stack;
        for (std::uint32_t f = 0; f < m_faces.patches.size(); ++f) {
            stack.push_back(m_h.face_node(f));
            while (!stack.empty()) {
                const std::uint32_t id = stack.back();
                stack.pop_back();
                const Node& n = m_h.node(id);
                if (n.is_leaf()) {
                    out.push_back(id);
                } else {
                    stack.push_back(n.first_child + 1);
                    stack.push_back(n.first_child);
                }
            }
        }
        return out;
    }

    /// Light reflected straight from emitters: the gather with emittance alone as radiosity.
    std::vector<Rgb> direct_irradiance() {
        Field direct;
        direct.resize(m_h.nodes().size());
        for (std::uint32_t i = 0; i < m_h.nodes().size(); ++i) {
            const Node& n = m_h.node(i);
            // Planar nodes emit from the front; a volume cluster's emittance is its mean.
            direct.radiosity[3 * i] = n.emittance;
            direct.radiosity[3 * i + 1] = n.planar() ? Rgb::Zero() : n.emittance;
            direct.radiosity[3 * i + 2] = n.planar() ? Rgb(0.5f * n.emittance) : n.emittance;
        }
        gather(direct.radiosity, direct.gathered);
        push_pull(m_h, m_h.root(), Rgb::Zero(), Rgb::Zero(), direct);
        return std::move(direct.irradiance);
    }

    /// Power leaving lit leaf sides that no surface receives, from cosine rays (independent of
    /// the links): sum over sides of B A times the fraction of its rays that leave the scene.
    std::array<double, 3> escaped_by_rays(const std::vector<std::uint32_t>& leaves) {
        const auto t = Clock::now();
        std::vector<std::uint32_t> lit;
        for (const std::uint32_t id : leaves) {
            for (int s = 0; s < 2; ++s) {
                if (luminance(m_field.radiosity[3 * id + s]) > 0) lit.push_back(2 * id + s);
            }
        }
        if (lit.empty()) return {0, 0, 0};
        int per_side = static_cast<int>(std::sqrt(double(k_escape_ray_budget) / lit.size()));
        per_side = std::clamp(per_side, 2, 16);
        const int count = per_side * per_side;
        std::vector<float> lost(lit.size(), 0);
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, lit.size(), 64),
            [&](const tbb::blocked_range<std::size_t>& r) {
                prepare_thread_for_rays();
                std::vector<Ray> rays(static_cast<std::size_t>(count));
                std::vector<Hit> hits(rays.size());
                for (std::size_t i = r.begin(); i < r.end(); ++i) {
                    const std::uint32_t id = lit[i] / 2;
                    const bool back = lit[i] & 1u;
                    const Node& n = m_h.node(id);
                    const Vec3 normal = back ? Vec3(-n.normal) : n.normal;
                    const Frame frame = Frame::from_normal(normal);
                    Rng rng(m_options.seed, k_stream_escape, lit[i]);
                    for (int k = 0; k < count; ++k) {
                        const float jx = (float(k % per_side) + rng.uniform()) / float(per_side);
                        const float jy = (float(k / per_side) + rng.uniform()) / float(per_side);
                        const SurfacePoint p = m_h.sample(id, 0, rng.uniform(), rng.uniform());
                        Ray& ray = rays[static_cast<std::size_t>(k)];
                        ray.origin = offset_ray_origin(p.position, normal);
                        ray.direction = frame.to_world(sample_cosine_hemisphere(
                            Vec2(std::min(jx, 0x1.fffffep-1f), std::min(jy, 0x1.fffffep-1f))));
                        ray.t_near = 0;
                        ray.t_far = k_infinity;
                    }
                    m_geometry.rays.intersect(rays, hits);
                    int missed = 0;
                    for (const Hit& h : hits) missed += !h.valid();
                    lost[i] = float(missed) / float(count);
                }
            });
        std::array<double, 3> escaped{0, 0, 0};
        for (std::size_t i = 0; i < lit.size(); ++i) {
            const Node& n = m_h.node(lit[i] / 2);
            const Rgb& b = m_field.radiosity[3 * (lit[i] / 2) + (lit[i] & 1u)];
            for (int c = 0; c < 3; ++c) escaped[c] += double(b[c]) * n.area * lost[i];
        }
        m_stats.escape_rays = std::uint64_t(count) * lit.size();
        m_stats.escape_seconds = seconds_since(t);
        return escaped;
    }

    /// The leaves `ids` as a patch mesh (positions: the input faces' vertices and the bisection
    /// midpoints, so that T-vertices can be found), with their radiosity per side.
    mesh::PatchMesh leaf_mesh(const std::vector<std::uint32_t>& ids,
                              std::vector<Rgb>& radiosity) const {
        mesh::PatchMesh pm;
        pm.positions = m_h.positions();
        pm.midpoint_of = m_h.midpoint_of();
        pm.repair = m_faces.repair;
        pm.patches.reserve(ids.size());
        radiosity.clear();
        for (const std::uint32_t id : ids) {
            const Node& n = m_h.node(id);
            mesh::Patch p = m_faces.patches[n.root_face];
            p.vertices = n.vertices;
            p.contact_edges = leaf_contact_edges(pm.positions, m_faces.patches[n.root_face], n);
            p.area = n.area;
            p.centroid = (pm.positions[n.vertices[0]] + pm.positions[n.vertices[1]] +
                          pm.positions[n.vertices[2]]) /
                         3.0f;
            pm.patches.push_back(p);
            pm.level.push_back(n.level);
            pm.input_face.push_back(n.root_face);
            pm.max_edge = std::max(pm.max_edge, n.longest_edge);
            for (int s = 0; s < 2; ++s) radiosity.push_back(m_field.radiosity[3 * id + s]);
        }
        return pm;
    }

    /// The final gather at the leaves' shading vertices (final_gather.h), and refinement of the
    /// leaves whose corners it finds to differ by more than the gather contrast: each pass
    /// splits those and gathers again, so shadow edges and corners get small leaves where the
    /// measured radiance bends, and nowhere else.
    VertexRadiance gather_and_refine() {
        const auto t = Clock::now();
        FinalGatherOptions g = m_options.gather;
        g.seed = m_options.seed;
        const float floor = static_cast<float>(m_average / std::numbers::pi);
        // Leaves may be split to half the solve's minimum size: the gather measures radiance at
        // points, so its refinement is not limited by the noise of small links.
        const float min_edge = 0.5f * m_min_edge;
        const int passes = m_options.gather_passes;
        const float contrast =
            m_options.gather_contrast > 0 ? m_options.gather_contrast : 0.25f * m_error;
        m_stats.gather_contrast = contrast;
        VertexRadiance vertices, previous;
        mesh::PatchMesh previous_mesh;
        // Passes that only decide splits gather with a quarter of the rays; the last, whose
        // values are the bake's, with all of them.
        FinalGatherOptions coarse = g;
        coarse.rays = std::max(1, g.rays / 4);
        bool last = passes == 0;
        for (int pass = 0;; ++pass) {
            const std::vector<std::uint32_t> ids = leaves();
            std::vector<Rgb> radiosity;
            mesh::PatchMesh pm = leaf_mesh(ids, radiosity);
            vertices = compute_vertex_radiance(pm, radiosity, radiosity, m_options.crease_angle);
            // The first pass reads the solved leaves; later ones the pass before, whose
            // direct light was measured at its vertices rather than estimated through links.
            // Lights are the input faces: coarser than the leaves, they stratify light samples.
            if (pass == 0) previous = vertices;
            const FinalGatherStats fs =
                final_gather(m_scene, m_faces, pass == 0 ? pm : previous_mesh, previous, pm,
                             vertices, last ? g : coarse, m_progress);
            m_stats.gather.vertex_sides += fs.vertex_sides;
            m_stats.gather.offset_sides += fs.offset_sides;
            m_stats.gather.gather_rays += fs.gather_rays;  // all passes
            m_stats.gather.shadow_rays += fs.shadow_rays;
            ++m_stats.gather_passes;
            if (last) break;
            std::vector<std::uint32_t> marked;
            const std::size_t allowed = splits_within_budget();
            for (std::size_t i = 0; i < ids.size(); ++i) {
                if (!m_h.can_split(ids[i], min_edge)) continue;
                if (marked.size() >= allowed) {
                    m_stats.memory_limit_reached = true;
                    break;
                }
                const auto& c = vertices.corners[i];
                for (int side = 0; side < 2; ++side) {
                    const auto& l = side == 0 ? vertices.radiance_front : vertices.radiance_back;
                    const float l0 = luminance(l[c[0]]), l1 = luminance(l[c[1]]),
                                l2 = luminance(l[c[2]]);
                    const float spread = std::max({l0, l1, l2}) - std::min({l0, l1, l2});
                    if (spread > contrast * ((l0 + l1 + l2) / 3.0f + floor)) {
                        marked.push_back(ids[i]);
                        break;
                    }
                }
            }
            m_stats.gather_splits += marked.size();
            previous = vertices;
            previous_mesh = std::move(pm);
            last = marked.empty() || pass + 1 >= passes;
            if (marked.empty()) continue;
            for (const std::uint32_t id : marked) split(id);
            // The new leaves' irradiance and radiosity from the links of their ancestors.
            gather(m_field.radiosity, m_field.gathered);
            push_pull(m_h, m_h.root(), Rgb::Zero(), Rgb::Zero(), m_field);
        }
        m_stats.gather.seconds = seconds_since(t);
        return vertices;
    }

    HierarchicalSolution finish() {
        HierarchicalSolution out;
        if (m_options.gather.rays > 0) out.vertices = gather_and_refine();
        const std::vector<std::uint32_t> ids = leaves();
        const std::vector<Rgb> direct_h = direct_irradiance();
        std::vector<Rgb> leaf_radiosity;
        out.patches = leaf_mesh(ids, leaf_radiosity);
        RadiositySolution& sol = out.solution;
        sol.radiosity = std::move(leaf_radiosity);
        HierarchyStats& stats = m_stats;
        EnergyBalance& energy = sol.energy;
        for (const std::uint32_t id : ids) {
            const Node& n = m_h.node(id);
            for (int s = 0; s < 2; ++s) {
                sol.direct.push_back(n.reflectance * direct_h[2 * id + s]);
                const Rgb& h = m_field.irradiance[2 * id + s];
                for (int c = 0; c < 3; ++c)
                    energy.absorbed[c] += (1.0 - double(n.reflectance[c])) * h[c] * n.area;
            }
            for (int c = 0; c < 3; ++c) energy.emitted[c] += double(n.emittance[c]) * n.area;
            if (stats.leaves_per_level.size() <= n.level)
                stats.leaves_per_level.resize(n.level + 1);
            ++stats.leaves_per_level[n.level];
            stats.max_level = std::max(stats.max_level, int(n.level));
        }
        energy.escaped_rays = escaped_by_rays(ids);
        for (int c = 0; c < 3; ++c) energy.escaped[c] = energy.emitted[c] - energy.absorbed[c];
        sol.iterations = m_total_sweeps;
        sol.history = std::move(m_history);
        sol.final_residual = stats.rounds.empty() ? 0 : stats.rounds.back().residual;
        sol.converged = sol.final_residual <= m_solver.tolerance;

        stats.input_faces = m_faces.patches.size();
        stats.elements = m_h.element_count();
        stats.leaves = ids.size();
        stats.clusters = m_h.cluster_count();
        stats.planar_clusters = m_h.planar_cluster_count();
        stats.curved_clusters = m_h.curved_cluster_count();
        stats.volume_clusters = stats.clusters - stats.planar_clusters;
        stats.links = count_links(m_h, m_links);
        stats.link_bytes = m_links.capacity() * sizeof(Link);
        stats.node_bytes = m_h.bytes() + m_field.radiosity.capacity() * sizeof(Rgb) * 2 +
                           m_field.irradiance.capacity() * sizeof(Rgb);
        stats.bytes_per_link = sizeof(Link);
        stats.error = m_error;
        stats.min_edge = m_min_edge;
        stats.link_samples = m_link_samples;
        stats.cluster_samples = m_cluster_samples;
        stats.gather_rays = m_options.gather.rays;
        stats.gather_light_samples = m_options.gather.rays > 0 ? m_options.gather.light_samples : 0;
        out.stats = std::move(stats);
        return out;
    }

    const mesh::Scene& m_scene;
    const mesh::PatchMesh& m_faces;
    Hierarchy m_h;
    /// Every ray of the hierarchical bake sees the input faces and the scene's mirror and glass.
    PatchRayScene m_geometry;
    LinkEstimator m_estimator;
    HierarchicalOptions m_options;
    SolverOptions m_solver;
    ProgressFn m_progress;
    float m_min_edge = 0, m_error = 0, m_root_area = 1;
    int m_link_samples = 0, m_cluster_samples = 0;
    std::size_t m_max_links = 0;
    Field m_field;
    std::vector<Link> m_links;
    Eigen::Array3d m_emitted = Eigen::Array3d::Zero();
    double m_area = 0, m_average = 0;
    std::uint64_t m_evaluated = 0;
    int m_total_sweeps = 0;
    std::vector<ResidualSample> m_history;
    HierarchyStats m_stats;
    Clock::time_point m_start;
};

void check(const HierarchicalOptions& o) {
    auto bad = [](const std::string& what) { throw InputError("hierarchical options: " + what); };
    if (!(o.error >= 0) || !std::isfinite(o.error)) bad("error must be a number >= 0");
    if (!(o.min_edge >= 0) || !std::isfinite(o.min_edge)) bad("min_edge must be a length >= 0");
    if (o.link_samples < 0 || o.link_samples > 4096) bad("link_samples must be in [0, 4096]");
    if (o.cluster_samples < 0 || o.cluster_samples > 4096)
        bad("cluster_samples must be in [0, 4096]");
    if (o.max_rounds < 1) bad("max_rounds must be at least 1");
    if (o.gather_passes < 0 || o.gather_passes > 16) bad("gather_passes must be in [0, 16]");
    if (!(o.gather_contrast >= 0) || !std::isfinite(o.gather_contrast))
        bad("gather_contrast must be a number >= 0");
    if (o.gather.rays < 0 || o.gather.rays > 65536) bad("gather rays must be in [0, 65536]");
}

}  // namespace

HierarchicalSolution solve_hierarchical(const mesh::Scene& scene, const mesh::PatchMesh& faces,
                                        const HierarchicalOptions& options,
                                        const SolverOptions& solver, const ProgressFn& progress) {
    check(options);
    if (faces.patches.empty()) throw InputError("hierarchical radiosity: no faces");
    Solver s(scene, faces, options, solver, progress);
    return s.run();
}

}  // namespace radbake::radiosity
