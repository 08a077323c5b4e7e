#ifndef ANNLOC_COMMON_ERROR_H_
#define ANNLOC_COMMON_ERROR_H_

#include <stdexcept>
#include <string>

namespace annloc {

// Bad input from outside the program: a missing or malformed file, an unknown
// configuration key, a NaN in a scan, a pose outside the map. The message is
// one line that names the file, line or key ("map.yaml:3: unknown key 'foo'").
// The CLI turns it into "annloc: error: <message>" and exit status 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// Throws InputError(message) unless 'condition' holds.
inline void Require(bool condition, const std::string& message) {
  if (!condition) throw InputError(message);
}
// The same for a literal, which becomes a std::string only on failure (a
// check in a per-scan path then costs no allocation).
inline void Require(bool condition, const char* message) {
  if (!condition) throw InputError(message);
}

}  // namespace annloc

#endif  // ANNLOC_COMMON_ERROR_H_
