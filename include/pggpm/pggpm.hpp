#pragma once
// Umbrella header: everything in the header-only library.

#include "pggpm/version.hpp"
#include "pggpm/core/assert.hpp"
#include "pggpm/io/binary.hpp"
#include "pggpm/io/file.hpp"
