#pragma once
// The checkpoint of a flat bake: what a bake killed at any moment needs to continue to the same
// bake.bin bytes. Kept in DIR/checkpoint/ beside the bake's files (layout in docs/bake-format.md,
// "Checkpoints"): state.txt (the scene's hash and the options, written first), rows.bin
// (form-factor rows, appended in checksummed chunks) and solve.bin (the solver's last state).
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "radiosity/bake_folder.h"
#include "radiosity/form_factors.h"
#include "radiosity/solvers.h"

namespace radbake::radiosity {

struct BakeOptions;

inline constexpr const char* k_checkpoint_folder_name = "checkpoint";

/// The options of a bake that its bytes depend on, one "name value" line each, in a fixed order.
std::vector<std::string> checkpoint_fingerprint(const BakeOptions& options);

/// A bake's checkpoint. Rows and solver states go to disk at most every `interval_seconds`
/// (each write flushed with fdatasync, so it survives a crash of the machine too) and at the end
/// of each phase. Events for tests (BakeEventFn): "form factor rows" after each batch of rows,
/// "form factors checkpoint" after each write of rows, "solve sweep" before each sweep, "solve
/// checkpoint" after each write of the solver's state.
class BakeCheckpoint : public FormFactorRowStore {
public:
    /// With `resume`, opens the checkpoint in `bake_folder` and checks that it was written for
    /// this scene and these options: InputError "DIR/checkpoint: written for another scene ..."
    /// or "... with other options (NAME: A there, B here)" otherwise; when there is none, starts
    /// a new one (resumed() is false). Without `resume`, removes any old checkpoint and starts a
    /// new one. Write failures throw InputError naming the file and the system's reason.
    BakeCheckpoint(const std::filesystem::path& bake_folder, std::uint64_t scene_hash,
                   std::vector<std::string> fingerprint, double interval_seconds, bool resume,
                   BakeEventFn event = {});
    ~BakeCheckpoint() override;
    BakeCheckpoint(const BakeCheckpoint&) = delete;
    BakeCheckpoint& operator=(const BakeCheckpoint&) = delete;

    /// True when an existing checkpoint was opened.
    bool resumed() const { return m_resumed; }
    const std::filesystem::path& folder() const { return m_folder; }
    /// Rows restore() handed back, and rows asked for, over every pass so far.
    std::size_t rows_restored() const { return m_rows_restored; }
    std::size_t rows_total() const { return m_rows_total; }

    std::size_t restore(std::vector<FormFactorRow>& rows) override;
    void computed(std::size_t first, std::span<const FormFactorRow> rows) override;
    void finished() override;

    /// Starts pass `pass` of a bake that solves more than once (contrast refinement: 0, then 1):
    /// each pass keeps its rows and solver state in files of its own (rows-1.bin, solve-1.bin;
    /// pass 0 in rows.bin and solve.bin). On resume, the pass's state is read again.
    void begin_pass(int pass);

    /// The solver state kept by an earlier run, if any.
    const SolverState* solver_state() const { return m_solver ? &*m_solver : nullptr; }
    /// For SolverOptions::on_sweep: writes the state when the interval has passed.
    void sweep(int iteration, std::span<const Rgb> radiosity,
               std::span<const ResidualSample> history);
    /// Writes the state of a finished solve (its end-of-phase checkpoint).
    void solved(int iteration, std::span<const Rgb> radiosity,
                std::span<const ResidualSample> history);

    /// Removes the checkpoint of `bake_folder` (after its bake is committed).
    static void remove(const std::filesystem::path& bake_folder);

private:
    bool due() const;
    void load_solver();
    std::filesystem::path file(const char* stem) const;
    void flush_rows();
    void write_solver(int iteration, std::span<const Rgb> radiosity,
                      std::span<const ResidualSample> history);

    std::filesystem::path m_folder;
    double m_interval;
    BakeEventFn m_event;
    bool m_resumed = false;
    std::size_t m_rows_restored = 0;
    std::size_t m_rows_total = 0;
    std::size_t m_next_row = 0;  ///< rows on disk or pending: [0, m_next_row)
    std::string m_pending;       ///< serialised rows not yet written
    int m_rows_fd = -1;
    std::optional<SolverState> m_solver;
    std::chrono::steady_clock::time_point m_last_write;
    int m_pass = 0;
};

}  // namespace radbake::radiosity
