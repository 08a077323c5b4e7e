// Validators shared by the commands (see commands.h).
#include <charconv>
#include <cstdint>
#include <string>

#include "apps/annloc/commands.h"

namespace annloc::cli {

CLI::Validator SeedCheck() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        uint64_t v = 0;
        const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || s[0] == '-' || s[0] == '+' || ec != std::errc() ||
            ptr != s.data() + s.size()) {
          return "a seed is an integer in [0, 18446744073709551615], got '" + s + "'";
        }
        return "";
      },
      "SEED");
}

}  // namespace annloc::cli
