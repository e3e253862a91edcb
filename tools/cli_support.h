#pragma once
// What the subcommands share beyond their own options: the global options on every command,
// scene warnings, checks of output paths before any work, and the memory plan check.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <string>

#include "mesh/scene.h"
#include "tools/commands.h"

namespace radbake::tools {

/// Adds --quiet, --threads and --max-memory to `app` (the top-level app and each subcommand, so
/// that they work before or after the subcommand's name).
void add_common_options(CLI::App& app, CommonOptions& common);

/// Prints each of the scene's warnings to stderr as "radbake: warning: ...", --quiet or not.
void print_warnings(const mesh::Scene& scene);

/// Fails (InputError naming `option`) unless `path` can become an output file ending in
/// `extension` ("" for any): its folder exists, and it is not a folder, FIFO, device or socket.
/// An empty path passes (the output was not asked for).
void check_output_file(const std::filesystem::path& path, const std::string& option,
                       const std::string& extension);

/// Fails unless `folder` is a folder or can be created (creates it): not a file or device.
void make_output_folder(const std::filesystem::path& folder, const std::string& option);

/// Physical memory of the machine in bytes (sysconf), 0 when unknown.
std::uint64_t physical_memory_bytes();

/// The --max-memory bound in bytes: the option's gigabytes (10^9 bytes), or 80% of physical
/// memory when it was not given.
std::uint64_t memory_limit_bytes(const CommonOptions& common);

/// Fails (InputError) when `estimate_bytes` exceeds the --max-memory bound; `what` says what
/// was planned ("a bake of 200000000 patches"). The message gives the estimate and the limit.
void check_memory_plan(std::uint64_t estimate_bytes, const std::string& what,
                       const CommonOptions& common);

}  // namespace radbake::tools
