// Replacement for TetGen 1.5.0's terminatetetgen(), the function every TetGen error path
// calls. Debian's libtet (built with TETLIBRARY) has it free the mesh and then throw the
// error code; the exception then unwinds tetrahedralize(), whose local tetgenmesh
// destructor frees the same memory again, so every TetGen error ended in a segmentation
// fault (seen with self-intersecting and nearly touching input). TetGen 1.5.1 dropped
// the first free. libtet calls terminatetetgen() through its PLT, so this definition in
// the executable takes precedence; it only throws, and the destructor frees once.
//
// This file must not include tetgen.h (which defines an inline terminatetetgen).

#include "volume/internal/tetgen_terminate.h"

class tetgenmesh;

void terminatetetgen(tetgenmesh* /*mesh*/, int code) { throw code; }

namespace arbor::detail {
int tetgen_terminate_replaced() { return 1; }
}  // namespace arbor::detail
