// C++ half of the cxx bridge of tests/cxx_checks.rs (feature `cxx-checks`): OpenMesh's
// readers and CGAL's cotangent weights and vertex areas, for cross-checks of ours.
#pragma once
#include "rust/cxx.h"

#include <cstdint>

namespace st_cxx {
struct MeshArrays;
struct CgalOperator;
struct CgalRegionParams;
struct CgalRegion;

// Reads `path` with OpenMesh::IO::read_mesh into a TriMesh_ArrayKernelT with double points;
// throws (an Err on the Rust side) when OpenMesh cannot read it.
MeshArrays openmesh_read(rust::Str path);

// Builds a CGAL::Surface_mesh (Simple_cartesian<double>) and returns, for every edge, the
// off-diagonal entry W_ij = -(cot a + cot b) / 2 (one cotangent on a boundary edge), and for
// every vertex its barycentric and mixed Voronoi areas from CGAL::Weights.
CgalOperator cgal_operator(rust::Slice<const double> positions,
                           rust::Slice<const std::uint32_t> triangles);

// CGAL's Shape_detection region growing (CGAL 5.5) on the triangle mesh, in three runs:
// - planes, over every triangle: Polygon_mesh::Least_squares_plane_fit_region (max distance of
//   a triangle's vertices to the plane, max angle of its normal to the plane's),
//   One_ring_neighbor_query, Least_squares_plane_fit_sorting;
// - then cylinders, and separately spheres, over the triangles outside the planar regions of at
//   least `min_plane_area`: Point_set::Least_squares_{cylinder,sphere}_fit_region on the
//   triangles as points with normals (centroid, unit normal), the same one-ring neighbours
//   (planar triangles left out) and the matching Point_set sorting. (A curved region takes
//   its first 6 neighbours unfitted, so seeded beside a plane it would fit the plane's
//   triangles too.)
// Each region is a set of triangle indices with its primitive refitted to the whole region by
// the fit CGAL's region type runs in update() (its own fit is private in 5.5):
// plane [nx, ny, nz, d] (n.p = d, n oriented as most of its triangles), cylinder
// [px, py, pz, ax, ay, az, r], sphere [cx, cy, cz, r].
rust::Vec<CgalRegion> cgal_regions(rust::Slice<const double> positions,
                                   rust::Slice<const std::uint32_t> triangles,
                                   const CgalRegionParams &params);

// The cylinder CGAL's Least_squares_cylinder_fit_region fits to the given triangles (as points
// with normals, shuffled with a fixed seed): [px, py, pz, ax, ay, az, r], empty when no pair
// of their normals is 0.01 apart.
rust::Vec<double> cgal_cylinder_fit(rust::Slice<const double> positions,
                                    rust::Slice<const std::uint32_t> triangles,
                                    rust::Slice<const std::uint32_t> subset);
} // namespace st_cxx
