#pragma once
// UTF-8 validation: names from input files (OBJ groups, MGF objects, glTF nodes, materials) are
// made valid UTF-8 once, at load, so every report and log that prints them is valid.

#include <string>
#include <string_view>

namespace wavelux {

// `text` with every byte that does not start or continue a valid UTF-8 sequence (overlong
// forms, surrogates and code points past U+10FFFF included) replaced by U+FFFD.
std::string ValidUtf8(std::string_view text);

}  // namespace wavelux
