#pragma once
// Line-by-line reading of the text model formats (OBJ, MTL, OFF) with errors that name the file
// and line: "floor.obj:17: face index 9 out of range (8 vertices)".
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace radbake::mesh {

/// The whole file as bytes; throws InputError "path: cannot open: ..." (missing, a folder,
/// unreadable) or "path: cannot read: ...".
std::string read_text_file(const std::filesystem::path& path);

/// Reads a whole text file up front (throws InputError "path: cannot open ..." if it cannot),
/// then hands out its lines with `#` comments, trailing whitespace and '\r' removed.
class LineReader {
public:
    explicit LineReader(const std::filesystem::path& path);

    /// Advances to the next line; false at the end of the file.
    bool next();
    /// The current line without its comment, split at spaces and tabs.
    const std::vector<std::string_view>& tokens() const { return m_tokens; }
    /// The current line's text after the first token, trimmed (for file names with spaces).
    std::string_view rest() const;
    int line_number() const { return m_line_number; }
    const std::filesystem::path& path() const { return m_path; }

    /// Throws InputError "path:line: message".
    [[noreturn]] void fail(const std::string& message) const;

    /// Token as a finite float; fails with "<what>: expected a number, got "x"" or
    /// "<what>: non-finite number "nan"" (also when it overflows single precision).
    float to_float(std::string_view token, std::string_view what) const;
    /// Token as a decimal integer (optional sign); fails like to_float.
    std::int64_t to_int(std::string_view token, std::string_view what) const;

private:
    std::filesystem::path m_path;
    std::string m_text;
    std::size_t m_offset = 0;
    int m_line_number = 0;
    std::string_view m_line;
    std::vector<std::string_view> m_tokens;
};

/// "what" in a message: `"x"` quoted, cut to 160 characters so the message stays one line.
std::string in_quotes(std::string_view text);

}  // namespace radbake::mesh
