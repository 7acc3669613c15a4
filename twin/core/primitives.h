#pragma once
// The paper's primitives (boxes and pyramids) and the polyhedral stand-ins for URDF's cylinders
// and spheres. Round shapes are circumscribed: the polyhedron contains the true solid and no
// point of its surface lies farther than the stated tolerance from the true surface, so a
// collision test on it never misses a contact of the true shape.

#include "twin/core/polyhedron.h"

namespace props {

// A box of edge lengths `size`, centred on the origin of X (URDF's convention).
ConvexPolyhedron makeBox(const Vec3& size, const Iso3& X = Iso3::Identity());

// A pyramid on a `base_x` by `base_y` rectangle centred in the plane z = 0, rising to height h.
// top_x = top_y = 0 makes an apex; positive values a frustum with that top rectangle.
ConvexPolyhedron makePyramid(double base_x, double base_y, double height, double top_x = 0.0,
                             double top_y = 0.0, const Iso3& X = Iso3::Identity());

// A cylinder along z, centred on the origin (URDF's convention): a circumscribed prism.
ConvexPolyhedron makeCylinder(double radius, double length, double tolerance,
                              const Iso3& X = Iso3::Identity());

// A sphere centred on the origin: a circumscribed latitude-longitude polyhedron.
ConvexPolyhedron makeSphere(double radius, double tolerance, const Iso3& X = Iso3::Identity());

// The number of sides of a circumscribed polygon of a circle of this radius whose corners stand
// at most `tolerance` outside the circle (at least 8).
int circumscribedSides(double radius, double tolerance);

}  // namespace props
