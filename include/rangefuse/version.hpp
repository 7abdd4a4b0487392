// The one source of rangefuse's version: CMake, pyproject.toml (scikit-build-core's
// regex provider) and rangefuse.__version__ all read RANGEFUSE_VERSION_STRING.
#pragma once

#define RANGEFUSE_VERSION_STRING "0.1.0"
