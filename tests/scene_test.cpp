#include <catch2/catch.hpp>
#include "scene/loader.h"
TEST_CASE("placeholder builtin loads", "[scene]") { REQUIRE(wavelux::BuiltinCornellBox().surfaces.size() > 0); }
