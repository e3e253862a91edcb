#pragma once
// The error vocabulary shared by every layer (namespace radbake): what is the user's input
// at fault, as one line naming the file and line or key.
#include <stdexcept>
#include <string>

namespace radbake {

/// Bad input from the user: a file, a scene key, an option. The message is one line that names
/// the file and line (or JSON key path). Tools print it and exit with code 2.
class InputError : public std::runtime_error {
public:
    explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace radbake
