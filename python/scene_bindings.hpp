// The module's traffic-scene and perception functions (scene_bindings.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace hjzones {
void bind_scene(pybind11::module_& m);
}
