// Base64 (RFC 4648, with padding), for binary data in JSON: pictures in reports and replies.
// Pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace aex {

std::string EncodeBase64(const std::vector<uint8_t>& bytes);
// Characters outside the alphabet (padding, line breaks) are skipped.
std::vector<uint8_t> DecodeBase64(const std::string& text);

}  // namespace aex
