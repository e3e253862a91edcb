#include "radiosity/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "mesh/fnv1a.h"
#include "mesh/progress.h"
#include "radiosity/bake.h"
#include "radiosity/bake_file.h"

namespace radbake::radiosity {
namespace {

namespace fs = std::filesystem;

constexpr const char* k_state_magic = "radbake checkpoint 2";
constexpr std::uint32_t k_rows_magic = 0x57524252;   // "RBRW" little-endian
constexpr std::uint32_t k_solve_magic = 0x56534252;  // "RBSV"

/// Little-endian appends to a byte string.
struct Out {
    std::string& bytes;
    void u32(std::uint32_t v) {
        for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<char>(v >> (8 * i)));
    }
    void u64(std::uint64_t v) {
        for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<char>(v >> (8 * i)));
    }
    void f32(float v) {
        std::uint32_t bits;
        std::memcpy(&bits, &v, 4);
        u32(bits);
    }
    void f64(double v) {
        std::uint64_t bits;
        std::memcpy(&bits, &v, 8);
        u64(bits);
    }
};

/// Little-endian reads from a byte range; `ok` turns false on reading past the end.
struct In {
    const char* p;
    const char* end;
    bool ok = true;
    bool need(std::size_t n) {
        if (!ok || static_cast<std::size_t>(end - p) < n) ok = false;
        return ok;
    }
    std::uint32_t u32() {
        if (!need(4)) return 0;
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v |= std::uint32_t(static_cast<unsigned char>(*p++)) << (8 * i);
        return v;
    }
    std::uint64_t u64() {
        if (!need(8)) return 0;
        std::uint64_t v = 0;
        for (int i = 0; i < 8; ++i) v |= std::uint64_t(static_cast<unsigned char>(*p++)) << (8 * i);
        return v;
    }
    float f32() {
        const std::uint32_t bits = u32();
        float v;
        std::memcpy(&v, &bits, 4);
        if (!std::isfinite(v)) ok = false;
        return v;
    }
    double f64() {
        const std::uint64_t bits = u64();
        double v;
        std::memcpy(&v, &bits, 8);
        return v;
    }
    /// A count of elements of at least `each` bytes that must fit in what is left.
    std::size_t count(std::size_t each) {
        const std::uint64_t n = u64();
        if (ok && n > static_cast<std::uint64_t>(end - p) / each) ok = false;
        return ok ? static_cast<std::size_t>(n) : 0;
    }
};

[[noreturn]] void fail_write(const fs::path& file, int error) {
    throw InputError(file.string() + ": cannot write (" + std::strerror(error) + ")");
}

std::string read_text(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

void serialise_row(const FormFactorRow& r, Out& out) {
    out.f32(r.lost);
    for (int c = 0; c < 3; ++c) out.f32(r.sky[c]);
    out.u64(r.rays);
    out.u64(r.lost_rays);
    out.u64(r.shadow_rays);
    out.u64(r.specular_rays);
    out.u64(r.columns.size());
    for (const std::uint32_t c : r.columns) out.u32(c);
    for (const float v : r.values) out.f32(v);
    out.u64(r.rgb_columns.size());
    for (const std::uint32_t c : r.rgb_columns) out.u32(c);
    for (const Rgb& v : r.rgb_values) {
        for (int c = 0; c < 3; ++c) out.f32(v[c]);
    }
}

bool parse_row(In& in, std::size_t unknowns, FormFactorRow& r) {
    r.lost = in.f32();
    for (int c = 0; c < 3; ++c) r.sky[c] = in.f32();
    r.rays = in.u64();
    r.lost_rays = in.u64();
    r.shadow_rays = in.u64();
    r.specular_rays = in.u64();
    r.columns.resize(in.count(8));
    r.values.resize(r.columns.size());
    for (std::uint32_t& c : r.columns) c = in.u32();
    for (float& v : r.values) v = in.f32();
    r.rgb_columns.resize(in.count(16));
    r.rgb_values.resize(r.rgb_columns.size());
    for (std::uint32_t& c : r.rgb_columns) c = in.u32();
    for (Rgb& v : r.rgb_values) {
        for (int c = 0; c < 3; ++c) v[c] = in.f32();
    }
    for (const std::uint32_t c : r.columns) in.ok = in.ok && c < unknowns;
    for (const std::uint32_t c : r.rgb_columns) in.ok = in.ok && c < unknowns;
    return in.ok;
}

std::string number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

/// The value of "name value" line `line`.
std::string value_of(const std::string& line) {
    const auto space = line.find(' ');
    return space == std::string::npos ? "" : line.substr(space + 1);
}
std::string name_of(const std::string& line) { return line.substr(0, line.find(' ')); }

}  // namespace

std::vector<std::string> checkpoint_fingerprint(const BakeOptions& o) {
    const FormFactorOptions& f = o.form_factors;
    return {
        "bake-format " + std::to_string(k_bake_version),
        "method " + std::string(bake_method_name(o.method)),
        "patch-size " + number(o.patches.max_edge),
        "patches " + std::to_string(o.patches.target_count),
        "remesh " + std::to_string(o.patches.remesh),
        "contacts " + std::to_string(o.patches.contacts.enabled),
        "contact-tolerance " + number(o.patches.contacts.tolerance),
        "contact-steiner-spacing " + number(o.patches.contacts.steiner_spacing),
        "rays-per-patch " +
            std::to_string(f.rays_per_patch > 0 ? f.rays_per_patch : k_default_rays_per_patch),
        "seed " + std::to_string(f.seed),
        "specular-paths " + std::to_string(f.specular_paths),
        "specular-depth " + std::to_string(f.specular_depth),
        "analytic-emitters " + std::to_string(f.analytic_emitters),
        "emitter-receiver-samples " + std::to_string(f.emitter_receiver_samples > 0
                                                         ? f.emitter_receiver_samples
                                                         : k_default_emitter_receiver_samples),
        "emitter-rays-per-patch " + std::to_string(f.emitter_rays_per_patch > 0
                                                       ? f.emitter_rays_per_patch
                                                       : k_default_emitter_rays_per_patch),
        "solver " + std::string(solver_method_name(o.solver.method)),
        "tolerance " + number(o.solver.tolerance),
        "max-iterations " + std::to_string(o.solver.max_iterations),
        "crease-angle " + number(o.crease_angle_degrees),
        "contrast " + number(o.contrast),
    };
}

BakeCheckpoint::BakeCheckpoint(const fs::path& bake_folder, std::uint64_t scene_hash,
                               std::vector<std::string> fingerprint, double interval_seconds,
                               bool resume, BakeEventFn event)
    : m_folder(bake_folder / k_checkpoint_folder_name),
      m_interval(interval_seconds),
      m_event(std::move(event)),
      m_last_write(std::chrono::steady_clock::now()) {
    const fs::path state = m_folder / "state.txt";
    std::vector<std::string> lines = {k_state_magic, "scene " + hash_text(scene_hash)};
    lines.insert(lines.end(), fingerprint.begin(), fingerprint.end());
    std::error_code ec;
    if (resume && fs::exists(state, ec)) {
        std::istringstream text(read_text(state));
        std::vector<std::string> there;
        for (std::string line; std::getline(text, line);) there.push_back(line);
        const std::string where = m_folder.string() + ": ";
        if (there.empty() || there[0] != k_state_magic) {
            throw InputError(where + "not a checkpoint of this radbake version");
        }
        if (there.size() < 2 || there[1] != lines[1]) {
            throw InputError(where + "written for another scene (scene hash " +
                             (there.size() < 2 ? "missing" : value_of(there[1])) + " there, " +
                             hash_text(scene_hash) + " here)");
        }
        for (std::size_t i = 2; i < lines.size(); ++i) {
            if (i < there.size() && there[i] == lines[i]) continue;
            const bool same_name = i < there.size() && name_of(there[i]) == name_of(lines[i]);
            throw InputError(where + "written with other options (" + name_of(lines[i]) + " " +
                             (same_name ? value_of(there[i]) : "missing") + " there, " +
                             value_of(lines[i]) + " here)");
        }
        if (there.size() != lines.size()) {
            throw InputError(where + "written with other options (" + there[lines.size()] + ")");
        }
        m_resumed = true;
        load_solver();
        return;
    }
    fs::remove_all(m_folder, ec);
    fs::create_directories(m_folder, ec);
    if (ec) fail_write(m_folder, ec.value());
    std::string text;
    for (const std::string& line : lines) text += line + "\n";
    write_atomically(state, [&](const fs::path& temporary) {
        write_file_bytes(temporary, text, state);
        sync_to_disk(temporary);
    });
    sync_to_disk(m_folder);
}

void BakeCheckpoint::load_solver() {
    m_solver.reset();
    const std::string solve = read_text(file("solve"));
    In in{solve.data(), solve.data() + solve.size()};
    if (solve.size() > 8 && in.u32() == k_solve_magic) {
        SolverState s;
        s.iteration = static_cast<int>(in.u32());
        s.history.resize(in.count(44));
        for (ResidualSample& h : s.history) {
            h.iteration = static_cast<int>(in.u32());
            h.seconds = in.f64();
            for (double& r : h.residual) r = in.f64();
        }
        s.radiosity.resize(in.count(12));
        for (Rgb& b : s.radiosity) {
            for (int c = 0; c < 3; ++c) b[c] = in.f32();
        }
        const std::size_t body = static_cast<std::size_t>(in.p - solve.data());
        const std::uint64_t sum = in.u64();
        if (in.ok && sum == fnv1a64(solve.data(), body)) m_solver = std::move(s);
    }
}

fs::path BakeCheckpoint::file(const char* stem) const {
    // Appended step by step: GCC 12 warns falsely (-Wrestrict) on "-" + std::to_string here.
    std::string name = stem;
    if (m_pass != 0) name += '-' + std::to_string(m_pass);
    name += ".bin";
    return m_folder / name;
}

void BakeCheckpoint::begin_pass(int pass) {
    if (m_rows_fd >= 0) {
        ::close(m_rows_fd);
        m_rows_fd = -1;
    }
    m_pass = pass;
    m_pending.clear();
    m_next_row = 0;
    m_solver.reset();
    if (m_resumed) load_solver();
}

BakeCheckpoint::~BakeCheckpoint() {
    if (m_rows_fd >= 0) ::close(m_rows_fd);
}

bool BakeCheckpoint::due() const { return seconds_since(m_last_write) >= m_interval; }

std::size_t BakeCheckpoint::restore(std::vector<FormFactorRow>& rows) {
    const fs::path file = this->file("rows");
    std::size_t valid = 0;  // bytes of whole, checked chunks
    std::size_t next = 0;
    if (m_resumed) {
        const std::string bytes = read_text(file);
        while (true) {
            In in{bytes.data() + valid, bytes.data() + bytes.size()};
            if (in.u32() != k_rows_magic) break;
            const std::uint64_t first = in.u64(), count = in.u64();
            const std::size_t payload = in.count(1);
            if (!in.ok || first != next || count > rows.size() - next) break;
            const std::uint64_t sum = fnv1a64(in.p, payload);
            In body{in.p, in.p + payload};
            bool good = true;
            for (std::uint64_t k = 0; k < count && good; ++k) {
                good = parse_row(body, rows.size(), rows[next + k]);
            }
            in.p += payload;
            if (!good || body.p != body.end || in.u64() != sum || !in.ok) {
                for (std::uint64_t k = 0; k < count; ++k) rows[next + k] = FormFactorRow{};
                break;
            }
            next += count;
            valid = static_cast<std::size_t>(in.p - bytes.data());
        }
    }
    m_rows_fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
    if (m_rows_fd < 0) fail_write(file, errno);
    // A chunk a kill cut short is dropped; appends continue after the last whole one.
    if (::ftruncate(m_rows_fd, static_cast<off_t>(valid)) != 0 ||
        ::lseek(m_rows_fd, static_cast<off_t>(valid), SEEK_SET) < 0) {
        fail_write(file, errno);
    }
    m_rows_restored += next;
    m_rows_total += rows.size();
    m_next_row = next;
    return next;
}

void BakeCheckpoint::computed(std::size_t first, std::span<const FormFactorRow> rows) {
    if (first != m_next_row) throw std::logic_error("checkpoint: rows out of order");
    std::string payload;
    Out out{payload};
    for (const FormFactorRow& r : rows) serialise_row(r, out);
    Out chunk{m_pending};
    chunk.u32(k_rows_magic);
    chunk.u64(first);
    chunk.u64(rows.size());
    chunk.u64(payload.size());
    m_pending += payload;
    chunk.u64(fnv1a64(payload.data(), payload.size()));
    m_next_row = first + rows.size();
    if (m_event) m_event("form factor rows");
    if (due()) {
        flush_rows();
        if (m_event) m_event("form factors checkpoint");
    }
}

void BakeCheckpoint::finished() {
    flush_rows();
    if (m_event) m_event("form factors done");
}

void BakeCheckpoint::flush_rows() {
    const fs::path file = this->file("rows");
    std::size_t done = 0;
    while (done < m_pending.size()) {
        const ssize_t n = ::write(m_rows_fd, m_pending.data() + done, m_pending.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) fail_write(file, n < 0 ? errno : ENOSPC);
        done += static_cast<std::size_t>(n);
    }
    if (::fdatasync(m_rows_fd) != 0) fail_write(file, errno);
    m_pending.clear();
    m_pending.shrink_to_fit();
    m_last_write = std::chrono::steady_clock::now();
}

void BakeCheckpoint::write_solver(int iteration, std::span<const Rgb> radiosity,
                                  std::span<const ResidualSample> history) {
    std::string bytes;
    Out out{bytes};
    out.u32(k_solve_magic);
    out.u32(static_cast<std::uint32_t>(iteration));
    out.u64(history.size());
    for (const ResidualSample& h : history) {
        out.u32(static_cast<std::uint32_t>(h.iteration));
        out.f64(h.seconds);
        for (const double r : h.residual) out.f64(r);
    }
    out.u64(radiosity.size());
    for (const Rgb& b : radiosity) {
        for (int c = 0; c < 3; ++c) out.f32(b[c]);
    }
    out.u64(fnv1a64(bytes.data(), bytes.size()));
    const fs::path file = this->file("solve");
    write_atomically(file, [&](const fs::path& temporary) {
        write_file_bytes(temporary, bytes, file);
        sync_to_disk(temporary);
    });
    m_last_write = std::chrono::steady_clock::now();
}

void BakeCheckpoint::sweep(int iteration, std::span<const Rgb> radiosity,
                           std::span<const ResidualSample> history) {
    if (m_event) m_event("solve sweep");
    if (!due()) return;
    write_solver(iteration, radiosity, history);
    if (m_event) m_event("solve checkpoint");
}

void BakeCheckpoint::solved(int iteration, std::span<const Rgb> radiosity,
                            std::span<const ResidualSample> history) {
    write_solver(iteration, radiosity, history);
    if (m_event) m_event("solve done");
}

void BakeCheckpoint::remove(const fs::path& bake_folder) {
    std::error_code ignored;
    fs::remove_all(bake_folder / k_checkpoint_folder_name, ignored);
}

}  // namespace radbake::radiosity
