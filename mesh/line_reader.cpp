#include "mesh/line_reader.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "mesh/errors.h"

namespace radbake::mesh {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view trim(std::string_view s) {
    while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
    while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
    return s;
}

}  // namespace

std::string in_quotes(std::string_view text) {
    std::string out = "\"";
    for (char c : text.substr(0, 160)) out += (static_cast<unsigned char>(c) < 32) ? '?' : c;
    if (text.size() > 160) out += "...";
    return out + "\"";
}

std::string read_text_file(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
        throw InputError(path.string() + ": cannot open: no such file");
    }
    if (std::filesystem::is_directory(path, ec)) {
        throw InputError(path.string() + ": cannot open: is a directory");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string() + ": cannot open: " + std::strerror(errno));
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) throw InputError(path.string() + ": cannot read: " + std::strerror(errno));
    return std::move(buffer).str();
}

LineReader::LineReader(const std::filesystem::path& path)
    : m_path(path), m_text(read_text_file(path)) {
    // Some editors start UTF-8 files with a byte-order mark; it is not part of the first line.
    if (m_text.rfind("\xEF\xBB\xBF", 0) == 0) m_offset = 3;
}

bool LineReader::next() {
    if (m_offset >= m_text.size()) return false;
    const std::size_t end = m_text.find('\n', m_offset);
    const std::size_t stop = end == std::string::npos ? m_text.size() : end;
    std::string_view line(m_text.data() + m_offset, stop - m_offset);
    m_offset = stop + 1;
    ++m_line_number;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) {
        line = line.substr(0, hash);
    }
    m_line = trim(line);
    m_tokens.clear();
    std::size_t i = 0;
    while (i < m_line.size()) {
        while (i < m_line.size() && is_space(m_line[i])) ++i;
        const std::size_t start = i;
        while (i < m_line.size() && !is_space(m_line[i])) ++i;
        if (i > start) m_tokens.push_back(m_line.substr(start, i - start));
    }
    return true;
}

std::string_view LineReader::rest() const {
    if (m_tokens.empty()) return {};
    const std::size_t after =
        static_cast<std::size_t>(m_tokens[0].data() - m_line.data()) + m_tokens[0].size();
    return trim(m_line.substr(after));
}

void LineReader::fail(const std::string& message) const {
    throw InputError(m_path.string() + ":" + std::to_string(m_line_number) + ": " + message);
}

float LineReader::to_float(std::string_view token, std::string_view what) const {
    std::string_view digits = token;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    const bool whole = end == digits.data() + digits.size();
    if (ec == std::errc::result_out_of_range && whole) {
        fail(std::string(what) + ": number " + in_quotes(token) + " is out of range");
    }
    if (ec != std::errc() || !whole || digits.empty()) {
        fail(std::string(what) + ": expected a number, got " + in_quotes(token));
    }
    if (!std::isfinite(value) || std::abs(value) > std::numeric_limits<float>::max()) {
        fail(std::string(what) + ": non-finite number " + in_quotes(token));
    }
    return static_cast<float>(value);
}

std::int64_t LineReader::to_int(std::string_view token, std::string_view what) const {
    std::string_view digits = token;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    std::int64_t value = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec != std::errc() || end != digits.data() + digits.size() || digits.empty()) {
        fail(std::string(what) + ": expected an integer, got " + in_quotes(token));
    }
    return value;
}

}  // namespace radbake::mesh
