#pragma once
// SHA-256 (FIPS 180-4) of a byte string, as 64 lowercase hex digits: the identity of a file the
// run writes (trajectory.csv), so that every stage can name the motion it used and anyone can
// check it with `sha256sum`.

#include <string>
#include <string_view>

namespace props {

std::string sha256Hex(std::string_view bytes);

}  // namespace props
