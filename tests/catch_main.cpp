// Catch2's main in its own TU: it is slow to compile (~20 s), so it is built once.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
