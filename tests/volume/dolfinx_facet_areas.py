#!/usr/bin/python3
"""Reads a Gmsh mesh with dolfinx (gmsh.open + gmshio.model_to_mesh, since Debian's
dolfinx 0.5 read_from_msh is broken) and prints one line per facet tag: "TAG AREA COUNT",
the area integrated by dolfinx (ufl ds over the tag) and the number of tagged facets,
then "cells N". Used by solver_tools_test.cpp; exits 1 with a message on any failure."""
import logging
import sys

logging.disable(logging.INFO)
try:
    import gmsh
    import numpy as np
    import ufl
    from dolfinx import fem, mesh as dmesh
    from dolfinx.io import gmshio
    from mpi4py import MPI
except Exception as e:  # the test reports this line as its failure
    print(f"cannot import dolfinx/gmsh: {e} (install python3-dolfinx python3-gmsh libgmsh-dev)")
    sys.exit(1)

path = sys.argv[1]
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.open(path)
mesh, cell_tags, facet_tags = gmshio.model_to_mesh(gmsh.model, MPI.COMM_WORLD, 0, gdim=3)
gmsh.finalize()
one = fem.Constant(mesh, np.float64(1.0))
# One compiled form for every tag: the facets of each tag are marked 1 in their own
# meshtags, so the form (and its JIT kernel) is the same each time.
for tag in sorted(set(int(t) for t in facet_tags.values)):
    facets = np.sort(facet_tags.indices[facet_tags.values == tag]).astype(np.int32)
    marker = dmesh.meshtags(mesh, 2, facets, np.ones(len(facets), dtype=np.int32))
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=marker)
    area = fem.assemble_scalar(fem.form(one * ds(1)))
    print(f"{tag} {area:.17g} {len(facets)}")
print(f"cells {mesh.topology.index_map(3).size_local}")
