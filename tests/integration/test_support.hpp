// Helpers for integration tests: the source tree, temp dirs and files (tests/support/paths.hpp)
// and the CLI (tests/support/cli.hpp).
#pragma once

#include "../support/cli.hpp"
#include "../support/paths.hpp"
