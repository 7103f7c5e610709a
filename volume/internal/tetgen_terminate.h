// Private to the volume module: see tetgen_terminate.cpp.
#pragma once

namespace arbor::detail {

/// Returns 1. Called by tetrahedralize_surface so that the object file holding the
/// terminatetetgen() replacement is always linked in.
int tetgen_terminate_replaced();

}  // namespace arbor::detail
