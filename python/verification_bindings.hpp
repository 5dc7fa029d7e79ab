// The module's verification functions (verification_bindings.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace hjzones {
void bind_verification(pybind11::module_& m);
}
