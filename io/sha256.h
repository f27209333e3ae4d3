// SHA-256 of a byte string, as 64 lowercase hex digits (FIPS 180-4), for the
// provenance of gain sets.
#pragma once

#include <string>

namespace fassmc {
std::string Sha256Hex(const std::string& data);
}  // namespace fassmc
