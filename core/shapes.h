// Analytic test shapes as triangle meshes (counter-clockwise seen from outside).
// Used by tests and benchmarks as fixtures whose truth is known in closed form.
#pragma once

#include "core/tri_mesh.h"

namespace arbor {

/// Regular tetrahedron inscribed in the unit sphere. χ = 2.
TriMesh make_tetrahedron();

/// Icosahedron subdivided `level` times and projected on the sphere. T = 20·4^level.
TriMesh make_icosphere(double radius, int level, const Vec3& center = Vec3::Zero());

/// Open tube x² + y² = r², 0 ≤ z ≤ length, `n_around` × `n_along` quads split in two.
/// Two border loops, χ = 0. Normals point away from the axis.
TriMesh make_open_cylinder(double radius, double length, int n_around, int n_along);

/// Closed capsule: cylinder of radius r from z = 0 to z = length with hemispherical ends.
/// `n_around` points around, rings spaced about evenly. Volume πr²L + 4/3 πr³.
TriMesh make_capsule(double radius, double length, int n_around);

/// Closed capsule with one flat (planar disc) end at z = 0 and a hemisphere at z = length.
TriMesh make_capsule_flat_end(double radius, double length, int n_around);

/// Torus with major radius R about the z axis and tube radius r. χ = 0.
TriMesh make_torus(double major_radius, double minor_radius, int n_major, int n_minor);

/// Open height-field patch z = (x² − y²)/2 · curvature over [−h, h]², n × n cells
/// (a saddle: principal curvatures ±curvature at the origin).
TriMesh make_saddle(double half_width, int n, double curvature);

}  // namespace arbor
